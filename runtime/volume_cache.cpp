#include "runtime/volume_cache.h"

#include <filesystem>
#include <utility>

namespace volscene {
namespace {

std::string resolvedKey(const std::string& path) {
  std::error_code ec;
  std::filesystem::path p =
      std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  return ec ? path : p.string();
}

}  // namespace

template <class Read>
VolumeReadResult VolumeCache::lookup(const std::string& key, Read read) {
  {
    std::lock_guard lock(mutex_);
    auto it = index_.find(key);
    if (it != index_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second);
      VolumeReadResult hit;
      hit.volume = it->second->volume;
      return hit;
    }
  }
  // Read outside the lock so that other files load meanwhile; two threads asking for the same
  // new file may both read it, and the first one's volume is kept.
  VolumeReadResult result = read();
  std::lock_guard lock(mutex_);
  ++reads_;
  if (!result) return result;
  auto it = index_.find(key);
  if (it != index_.end()) {
    result.volume = it->second->volume;
    return result;
  }
  size_t bytes = result.volume->voxels ? result.volume->voxels->size() : 0;
  lru_.push_front({key, result.volume, bytes});
  index_[key] = lru_.begin();
  held_ += bytes;
  evictLocked();
  return result;
}

void VolumeCache::evictLocked() {
  for (auto it = lru_.end(); held_ > budget_ && it != lru_.begin();) {
    --it;
    if (it->volume.use_count() > 1) continue;  // someone else still holds it
    held_ -= it->bytes;
    index_.erase(it->key);
    it = lru_.erase(it);
  }
}

bool VolumeCache::trim() {
  std::lock_guard lock(mutex_);
  evictLocked();
  return held_ <= budget_;
}

void VolumeCache::setBudget(size_t bytes) {
  std::lock_guard lock(mutex_);
  budget_ = bytes;
  evictLocked();
}

size_t VolumeCache::budget() const {
  std::lock_guard lock(mutex_);
  return budget_;
}

VolumeReadResult VolumeCache::get(const std::string& path, const VolumeReadOptions& options) {
  return lookup(resolvedKey(path), [&] { return readVolume(path, options); });
}

VolumeReadResult VolumeCache::getRaw(const std::string& path, glm::ivec3 dims, VoxelType type,
                                     const VolumeReadOptions& options) {
  std::string key = resolvedKey(path) + "#" + std::to_string(dims.x) + "x" +
                    std::to_string(dims.y) + "x" + std::to_string(dims.z) + "_" +
                    std::string(voxelTypeName(type));
  return lookup(key, [&] { return readRawVolume(path, dims, type, options); });
}

size_t VolumeCache::readCount() const {
  std::lock_guard lock(mutex_);
  return reads_;
}

size_t VolumeCache::bytesHeld() const {
  std::lock_guard lock(mutex_);
  return held_;
}

void VolumeCache::adopt(VolumeCache&& other) {
  std::scoped_lock lock(mutex_, other.mutex_);
  for (Entry& entry : other.lru_) {
    if (index_.count(entry.key)) continue;
    lru_.push_back(std::move(entry));
    index_[lru_.back().key] = std::prev(lru_.end());
    held_ += lru_.back().bytes;
  }
  other.lru_.clear();
  other.index_.clear();
  other.held_ = 0;
  reads_ += std::exchange(other.reads_, 0);
  evictLocked();
}

size_t VolumeCache::size() const {
  std::lock_guard lock(mutex_);
  return lru_.size();
}

}  // namespace volscene
