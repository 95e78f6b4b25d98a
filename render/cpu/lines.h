#pragma once

// Lines and points (IndexedLineSet, LineSet, PointSet, the Geometry2D polylines) for the CPU
// renderers, as one-pixel-wide fragments with a stated footprint, the one a GL rasteriser
// gives a 1-pixel line or point:
// - a segment covers a ray whose image position q (in pixels) lies, along the image axis the
//   segment runs across less steeply (its minor axis), within half a pixel of the segment's
//   image, where q's major-axis coordinate lies in [start, end) of the segment's image (so a
//   polyline covers its shared vertices once); at a pixel centre this is one pixel per column
//   (or row), as a GL line of width 1 is drawn;
// - a point covers the rays whose image position falls in the pixel its projection falls in.
// The fragment lies on the segment at the point whose image is the footprint's centre (found
// perspective-correctly), at that point's eye depth.

#include <cstdint>
#include <utility>
#include <vector>

#include "render/cpu/bvh.h"
#include "runtime/render_list.h"

namespace volscene {

/// One ray's fragment of a line or point: the batch (index into RenderList::surfaces), the
/// segment or point (its first index's position in the mesh's index list), where on the
/// primitive it lies, and the interpolated vertex colour when the mesh has colours.
struct LineHit {
  uint32_t batch = 0;
  uint32_t index = 0;
  double t = 0.0;
  glm::dvec3 point{0.0};
  glm::dvec4 color{1.0};
};

/// The line and point batches of a render list projected for one image size, binned in
/// image tiles. Read-only after construction, so many threads may query it at once.
class ScreenLines {
 public:
  ScreenLines() = default;
  ScreenLines(const RenderList& list, int width, int height);

  bool empty() const { return primitives_.empty(); }
  /// Calls f(const LineHit&) for each fragment on `ray` (unit direction from the camera)
  /// with tNear < t < tFar, in list order.
  template <class F>
  void forEachHit(const Ray& ray, double tNear, double tFar, F&& f) const {
    glm::dvec2 q(0.0);
    size_t cell = 0;
    if (primitives_.empty() || !locate(ray, q, cell)) return;
    for (uint32_t k = cellStart_[cell]; k < cellStart_[cell + 1]; ++k) {
      LineHit hit;
      if (covers(cellItems_[k], ray, q, hit) && hit.t > tNear && hit.t < tFar) f(hit);
    }
  }

 private:
  struct Piece {
    glm::dvec3 world0{0.0}, world1{0.0};
    glm::dvec2 window0{0.0}, window1{0.0};  ///< pixels, origin at the top-left corner
    double w0 = 1.0, w1 = 1.0;              ///< clip-space w, for perspective-correct weights
    glm::dvec4 color0{1.0}, color1{1.0};
    uint32_t batch = 0, index = 0;
    bool point = false;
  };
  void add(const Piece& p);
  /// The ray's image position and tile; false when it misses the image.
  bool locate(const Ray& ray, glm::dvec2& q, size_t& cell) const;
  /// True when piece i covers the ray at image position q; fills `hit`.
  bool covers(uint32_t i, const Ray& ray, glm::dvec2 q, LineHit& hit) const;
  /// Appends (cell, primitive) for every cell the image box lo..hi overlaps.
  void binCells(std::vector<std::pair<uint32_t, uint32_t>>& binned, uint32_t primitive,
                glm::dvec2 lo, glm::dvec2 hi) const;
  glm::dvec2 window(const glm::dvec4& clip) const;

  int width_ = 0, height_ = 0, cellsX_ = 0, cellsY_ = 0;
  glm::dmat4 worldToClip_{1.0};
  glm::dvec3 eye_{0.0}, forward_{0.0, 0.0, -1.0};
  std::vector<Piece> primitives_;
  std::vector<uint32_t> cellStart_;  ///< per cell, into cellItems_
  std::vector<uint32_t> cellItems_;
};

}  // namespace volscene
