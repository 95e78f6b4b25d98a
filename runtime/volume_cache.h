#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "runtime/volume_io.h"

namespace volscene {

/// Volumes read once per resolved absolute path and shared: a url used twice, or by two
/// worlds, reads its file once. Entries that only the cache holds are evicted least
/// recently used first when the held bytes exceed the budget (on each read, and on trim()
/// at the end of each frame); an evicted volume is read again when asked for. Failed reads
/// are not kept.
class VolumeCache {
 public:
  explicit VolumeCache(size_t byteBudget = size_t{2} << 30) : budget_(byteBudget) {}

  /// The volume at `path`, read now or shared from an earlier read.
  VolumeReadResult get(const std::string& path, const VolumeReadOptions& options = {});
  /// The headerless raw file at `path` with the given dims and type (keyed with them).
  VolumeReadResult getRaw(const std::string& path, glm::ivec3 dims, VoxelType type,
                          const VolumeReadOptions& options = {});

  /// Drops the least recently used volumes that nothing outside the cache holds until the
  /// held bytes fit the budget. True when they fit.
  bool trim();
  /// Sets the budget in voxel bytes (and trims to it).
  void setBudget(size_t bytes);
  size_t budget() const;

  /// How many times a file was actually read (for tests).
  size_t readCount() const;
  /// Voxel bytes of the volumes the cache holds.
  size_t bytesHeld() const;
  /// Volumes the cache holds.
  size_t size() const;
  /// Takes over the volumes `other` holds (those this cache lacks), leaving it empty.
  void adopt(VolumeCache&& other);

 private:
  struct Entry {
    std::string key;
    std::shared_ptr<const VolumeData> volume;
    size_t bytes = 0;
  };
  template <class Read>
  VolumeReadResult lookup(const std::string& key, Read read);
  /// Evicts as trim() does; the caller holds mutex_.
  void evictLocked();

  size_t budget_;
  size_t held_ = 0;
  size_t reads_ = 0;
  /// Most recently used first.
  std::list<Entry> lru_;
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  mutable std::mutex mutex_;
};

}  // namespace volscene
