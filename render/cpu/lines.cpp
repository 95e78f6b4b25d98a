#include "render/cpu/lines.h"

#include <algorithm>
#include <cmath>

namespace volscene {

namespace {

constexpr int kCellSize = 16;

// Where along its minor axis a segment's image crosses major coordinate m: measured from
// the nearer end, so that a far-off other end costs no precision. covers() and the binning
// share it, so what one finds the other has binned.
double minorAt(const glm::dvec2& w0, const glm::dvec2& w1, int major, double m) {
  int minor = 1 - major;
  glm::dvec2 d = w1 - w0;
  if (std::abs(m - w0[major]) <= std::abs(w1[major] - m))
    return w0[minor] + (m - w0[major]) / d[major] * d[minor];
  return w1[minor] - (w1[major] - m) / d[major] * d[minor];
}

bool finite(const glm::dvec4& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}

}  // namespace

ScreenLines::ScreenLines(const RenderList& list, int width, int height)
    : width_(std::max(width, 1)), height_(std::max(height, 1)) {
  const Camera& camera = list.camera;
  worldToClip_ =
      glm::dmat4(camera.projectionMatrix(width_, height_)) * glm::dmat4(camera.viewMatrix());
  eye_ = glm::dvec3(camera.position);
  forward_ = glm::normalize(glm::dvec3(glm::mat3_cast(camera.orientation) * glm::vec3(0, 0, -1)));
  cellsX_ = (width_ + kCellSize - 1) / kCellSize;
  cellsY_ = (height_ + kCellSize - 1) / kCellSize;

  for (size_t b = 0; b < list.surfaces.size(); ++b) {
    const SurfaceBatch& batch = list.surfaces[b];
    if (!batch.mesh || batch.mesh->primitive == Primitive::triangles) continue;
    const Mesh& mesh = *batch.mesh;
    const bool point = mesh.primitive == Primitive::points;
    const size_t per = point ? 1 : 2;
    const bool colored = mesh.colors.size() == mesh.positions.size();
    glm::dmat4 model(batch.modelMatrix);
    for (size_t i = 0; i + per <= mesh.indices.size(); i += per) {
      uint32_t a = mesh.indices[i], c = mesh.indices[i + per - 1];
      if (a >= mesh.positions.size() || c >= mesh.positions.size()) continue;
      Piece p;
      p.batch = static_cast<uint32_t>(b);
      p.index = static_cast<uint32_t>(i);
      p.point = point;
      p.world0 = glm::dvec3(model * glm::dvec4(glm::dvec3(mesh.positions[a]), 1.0));
      p.world1 = glm::dvec3(model * glm::dvec4(glm::dvec3(mesh.positions[c]), 1.0));
      if (colored) {
        p.color0 = glm::dvec4(mesh.colors[a]);
        p.color1 = glm::dvec4(mesh.colors[c]);
      }
      add(p);
    }
  }

  // Cell lists in (cell, primitive) order, so every query sees its candidates in list order.
  std::vector<std::pair<uint32_t, uint32_t>> binned;
  for (uint32_t i = 0; i < primitives_.size(); ++i) {
    const Piece& p = primitives_[i];
    if (p.point) {
      binCells(binned, i, p.window0 - 1.0, p.window0 + 1.0);
      continue;
    }
    // Walk the segment's part on the image (one pixel wider) one cell length at a time
    // along its major axis, in image coordinates: a segment reaching far off the image
    // still takes at most the image side over the cell size steps.
    glm::dvec2 d = p.window1 - p.window0;
    int major = std::abs(d.x) >= std::abs(d.y) ? 0 : 1, minor = 1 - major;
    double limit = major == 0 ? width_ : height_;
    double first = std::max(std::min(p.window0[major], p.window1[major]), -1.0);
    double last = std::min(std::max(p.window0[major], p.window1[major]), limit + 1.0);
    auto at = [&](double m) {
      glm::dvec2 q;
      q[major] = m;
      q[minor] = minorAt(p.window0, p.window1, major, m);
      return q;
    };
    for (double m = first; m < last; m += kCellSize) {
      glm::dvec2 a = at(m), b = at(std::min(m + kCellSize, last));
      binCells(binned, i, glm::min(a, b) - 1.0, glm::max(a, b) + 1.0);
    }
  }
  // Neighbouring chunks of one segment overlap the same cells: each pair once.
  std::sort(binned.begin(), binned.end());
  binned.erase(std::unique(binned.begin(), binned.end()), binned.end());
  cellStart_.assign(static_cast<size_t>(cellsX_) * static_cast<size_t>(cellsY_) + 1, 0);
  for (const auto& [cell, primitive] : binned) ++cellStart_[cell + 1];
  for (size_t c = 1; c < cellStart_.size(); ++c) cellStart_[c] += cellStart_[c - 1];
  cellItems_.reserve(binned.size());
  for (const auto& entry : binned) cellItems_.push_back(entry.second);
}

glm::dvec2 ScreenLines::window(const glm::dvec4& clip) const {
  glm::dvec2 ndc = glm::dvec2(clip) / clip.w;
  return {(ndc.x + 1.0) * 0.5 * width_, (1.0 - ndc.y) * 0.5 * height_};
}

void ScreenLines::add(const Piece& given) {
  Piece p = given;
  glm::dvec4 c0 = worldToClip_ * glm::dvec4(p.world0, 1.0);
  glm::dvec4 c1 = worldToClip_ * glm::dvec4(p.world1, 1.0);
  if (!finite(c0) || !finite(c1)) return;
  // Clip to the near (z ≥ −w) and far (z ≤ w) planes, as GL clips a primitive.
  for (double side : {1.0, -1.0}) {
    double d0 = c0.w + side * c0.z, d1 = c1.w + side * c1.z;
    if (d0 < 0.0 && d1 < 0.0) return;
    if (p.point && d0 < 0.0) return;
    if (d0 >= 0.0 && d1 >= 0.0) continue;
    double f = d0 / (d0 - d1);
    glm::dvec4 cut = glm::mix(c0, c1, f);
    glm::dvec3 world = glm::mix(p.world0, p.world1, f);
    glm::dvec4 color = glm::mix(p.color0, p.color1, f);
    if (d0 < 0.0) {
      c0 = cut, p.world0 = world, p.color0 = color;
    } else {
      c1 = cut, p.world1 = world, p.color1 = color;
    }
  }
  if (!(c0.w > 0.0) || !(c1.w > 0.0)) return;
  p.window0 = window(c0);
  p.window1 = window(c1);
  p.w0 = c0.w;
  p.w1 = c1.w;
  glm::dvec2 d = p.window1 - p.window0;
  if (!std::isfinite(d.x) || !std::isfinite(d.y)) return;
  // A segment whose image is a single point covers no pixel centre's column or row.
  if (!p.point && std::max(std::abs(d.x), std::abs(d.y)) <= 0.0) return;
  primitives_.push_back(p);
}

void ScreenLines::binCells(std::vector<std::pair<uint32_t, uint32_t>>& binned, uint32_t primitive,
                           glm::dvec2 lo, glm::dvec2 hi) const {
  int x0 = static_cast<int>(std::floor(std::max(lo.x, 0.0) / kCellSize));
  int y0 = static_cast<int>(std::floor(std::max(lo.y, 0.0) / kCellSize));
  int x1 = static_cast<int>(std::floor(std::min(hi.x, width_ - 1e-9) / kCellSize));
  int y1 = static_cast<int>(std::floor(std::min(hi.y, height_ - 1e-9) / kCellSize));
  for (int y = y0; y <= std::min(y1, cellsY_ - 1); ++y)
    for (int x = x0; x <= std::min(x1, cellsX_ - 1); ++x)
      binned.emplace_back(static_cast<uint32_t>(y * cellsX_ + x), primitive);
}

bool ScreenLines::locate(const Ray& ray, glm::dvec2& q, size_t& cell) const {
  if (!(glm::dot(ray.direction, forward_) > 0.0)) return false;
  glm::dvec4 clip = worldToClip_ * glm::dvec4(ray.origin + ray.direction, 1.0);
  if (!(clip.w > 0.0)) return false;
  q = window(clip);
  if (!(q.x >= 0.0 && q.x < width_ && q.y >= 0.0 && q.y < height_)) return false;
  cell = static_cast<size_t>(static_cast<int>(q.y) / kCellSize * cellsX_ +
                             static_cast<int>(q.x) / kCellSize);
  return true;
}

bool ScreenLines::covers(uint32_t i, const Ray& ray, glm::dvec2 q, LineHit& hit) const {
  const Piece& p = primitives_[i];
  double u = 0.0;
  if (p.point) {
    glm::dvec2 off = q - p.window0;
    if (!(off.x > -0.5 && off.x <= 0.5 && off.y > -0.5 && off.y <= 0.5)) return false;
  } else {
    glm::dvec2 d = p.window1 - p.window0;
    int major = std::abs(d.x) >= std::abs(d.y) ? 0 : 1, minor = 1 - major;
    // The fractions of the segment before and after q's major coordinate: q is covered in
    // [start, end), and s is taken from the nearer end.
    double before = (q[major] - p.window0[major]) / d[major];
    double after = (p.window1[major] - q[major]) / d[major];
    if (!(before >= 0.0 && after > 0.0)) return false;
    double s = before <= after ? before : 1.0 - after;
    double across = q[minor] - minorAt(p.window0, p.window1, major, q[major]);
    if (!(across > -0.5 && across <= 0.5)) return false;
    // Image-space s to the segment's own parameter: linear in 1/w.
    u = (s / p.w1) / ((1.0 - s) / p.w0 + s / p.w1);
  }
  hit.batch = p.batch;
  hit.index = p.index;
  hit.point = glm::mix(p.world0, p.world1, u);
  hit.color = glm::mix(p.color0, p.color1, u);
  hit.t = glm::dot(hit.point - ray.origin, forward_) / glm::dot(ray.direction, forward_);
  return true;
}

}  // namespace volscene
