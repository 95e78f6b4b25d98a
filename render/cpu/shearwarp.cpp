#include "render/cpu/shearwarp.h"

#include <algorithm>
#include <atomic>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <tuple>

#include "render/cpu/clip.h"
#include "render/cpu/reference.h"
#include "render/cpu/shading.h"

namespace volscene {

namespace {

// As the reference: opacity 1 lets 1e-6 through per unitDistance, so σ stays finite.
constexpr double kMaxOpacity = 1.0 - 1.0 / 1048576.0;
// A base-plane pixel below this transmittance is opaque: nothing behind it can change the
// final pixel by more than 1e-4.
constexpr float kOpaqueTransmittance = 1e-4f;
// Image pixels per base-plane pixel beyond which the base plane is made finer: up to it the
// warp's bilinear magnification costs little accuracy (the bench worlds are below it and
// unchanged), and a finer base plane much time.
constexpr double kMaxMagnification = 4.0;
// The base plane's longest side; beyond it (a viewer very close to a slice) pixels grow.
constexpr int kMaxBaseSide = 4096;

/// One non-transparent classified voxel. κ is the optical depth over one unitDistance
/// (−ln(1 − α) times 1 − Material.transparency); the emission is κ·C, so that bilinear
/// interpolation weights colours by their extinction.
struct Voxel {
  float kappa = 0.0f;
  glm::vec3 emission{0.0f};
};

/// Voxels start .. end − 1 of one row are not transparent; their data begins at `offset`.
struct Run {
  int32_t start = 0, end = 0;
  uint32_t offset = 0;
};

/// A volume classified and run-length encoded for one principal axis c: slices k along c,
/// rows j along (c + 2) % 3, voxels i along (c + 1) % 3.
struct ClassifiedVolume {
  int axis = 2;
  glm::ivec3 dims{0};             ///< ni, nj, nk
  std::vector<uint32_t> rowRuns;  ///< runs of row (k, j) are rowRuns[k·nj + j] .. next − 1
  std::vector<Run> runs;
  std::vector<Voxel> voxels;
  /// Lit volumes: index-space gradient per stored voxel (parallel to `voxels`).
  std::vector<glm::vec3> gradients;
  std::shared_ptr<const VolumeData> data;  ///< keeps the key's data address unique
};

glm::dvec3 permute(const glm::dvec3& p, int axis) {
  return {p[(axis + 1) % 3], p[(axis + 2) % 3], p[axis]};
}

glm::dvec3 unpermute(const glm::dvec3& q, int axis) {
  glm::dvec3 p;
  p[(axis + 1) % 3] = q.x;
  p[(axis + 2) % 3] = q.y;
  p[axis] = q.z;
  return p;
}

uint64_t hashBytes(uint64_t h, const void* bytes, size_t n) {
  const auto* b = static_cast<const unsigned char*>(bytes);
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;  // FNV-1a
  return h;
}

/// Everything classification reads besides the voxels themselves.
uint64_t classificationHash(const VolumeInstance& v, double extinctionScale) {
  uint64_t h = 14695981039346656037ull;
  const TransferFunction& tf = v.transfer;
  h = hashBytes(h, tf.key.data(), tf.key.size() * sizeof(float));
  h = hashBytes(h, tf.color.data(), tf.color.size() * sizeof(glm::vec3));
  h = hashBytes(h, tf.opacity.data(), tf.opacity.size() * sizeof(float));
  h = hashBytes(h, &v.valueRange, sizeof v.valueRange);
  h = hashBytes(h, &extinctionScale, sizeof extinctionScale);
  bool lit = v.material.has_value();
  return hashBytes(h, &lit, sizeof lit);
}

std::shared_ptr<const ClassifiedVolume> classify(const VolumeInstance& instance, int axis,
                                                 double extinctionScale) {
  const VolumeData& data = *instance.data;
  auto out = std::make_shared<ClassifiedVolume>();
  out->axis = axis;
  out->data = instance.data;
  int ai = (axis + 1) % 3, aj = (axis + 2) % 3;
  int ni = data.dims[ai], nj = data.dims[aj], nk = data.dims[axis];
  out->dims = {ni, nj, nk};
  double lo = instance.valueRange.x, hi = instance.valueRange.y;
  double scale = hi > lo ? 1.0 / (hi - lo) : 0.0;  // a degenerate range maps to 0
  bool lit = instance.material.has_value();
  glm::ivec3 n = data.dims;
  auto value = [&](glm::ivec3 p) {
    p = glm::clamp(p, glm::ivec3(0), n - 1);
    return data.value(p.x, p.y, p.z);
  };
  out->rowRuns.reserve(static_cast<size_t>(nk) * static_cast<size_t>(nj) + 1);
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j) {
      out->rowRuns.push_back(static_cast<uint32_t>(out->runs.size()));
      bool inRun = false;
      for (int i = 0; i < ni; ++i) {
        glm::ivec3 p;
        p[ai] = i;
        p[aj] = j;
        p[axis] = k;
        double v = (value(p) - lo) * scale;
        glm::vec4 c = instance.transfer.evaluate(static_cast<float>(v));
        double alpha = std::min(static_cast<double>(c.a), kMaxOpacity);
        if (!(alpha > 0.0)) {
          inRun = false;
          continue;
        }
        if (!inRun) {
          out->runs.push_back({i, i, static_cast<uint32_t>(out->voxels.size())});
          inRun = true;
        }
        ++out->runs.back().end;
        auto kappa = static_cast<float>(-std::log1p(-alpha) * extinctionScale);
        out->voxels.push_back({kappa, kappa * glm::vec3(c)});
        if (lit) {
          glm::vec3 g;
          for (int a = 0; a < 3; ++a) {
            glm::ivec3 e(0);
            e[a] = 1;
            g[a] = static_cast<float>(0.5 * (value(p + e) - value(p - e)));
          }
          out->gradients.push_back(g);
        }
      }
    }
  out->rowRuns.push_back(static_cast<uint32_t>(out->runs.size()));
  return out;
}

/// Walks one voxel row's runs for ascending voxel indices.
struct RowCursor {
  const Run* run = nullptr;
  const Run* end = nullptr;
  const Voxel* voxels = nullptr;
  const glm::vec3* gradients = nullptr;

  /// Moves to the first run that ends after voxel i (i never decreases).
  void seek(int i) {
    while (run != end && run->end <= i) ++run;
  }
  /// Index into the volume's voxels of voxel i (i at or after the seek position), or −1.
  int64_t find(int i) const {
    for (const Run* r = run; r != end && r->start <= i; ++r)
      if (i < r->end) return static_cast<int64_t>(r->offset) + (i - r->start);
    return -1;
  }
  /// The first non-transparent voxel at or after i, or INT_MAX.
  int next(int i) const {
    for (const Run* r = run; r != end; ++r)
      if (r->end > i) return std::max(r->start, i);
    return INT_MAX;
  }
};

/// Bilinear weights and the four voxels around a sample in one slice.
struct Footprint {
  int64_t at[4] = {-1, -1, -1, -1};  ///< (i0, j0), (i1, j0), (i0, j1), (i1, j1)
  float w[4] = {0, 0, 0, 0};
};

/// The next pixel at or after x whose transmittance is not yet below kOpaqueTransmittance:
/// the paper's opaque-pixel runs as a path-compressed skip list.
struct LivePixels {
  std::vector<int> next;
  void reset(int width) {
    next.resize(static_cast<size_t>(width) + 1);
    for (int x = 0; x <= width; ++x) next[static_cast<size_t>(x)] = x;
  }
  int find(int x) {
    while (next[static_cast<size_t>(x)] != x) {
      int up = next[static_cast<size_t>(next[static_cast<size_t>(x)])];
      next[static_cast<size_t>(x)] = up;
      x = up;
    }
    return x;
  }
  void kill(int x) { next[static_cast<size_t>(x)] = x + 1; }
};

/// Where a base-plane pixel (column x of its row) records the colour and transmittance it
/// has composited up to position m along the slice sequence (slice m stands for
/// m − ½ .. m + ½): into its view's partials[slot].
struct PartialQuery {
  int x = 0;
  double m = 0.0;
  uint32_t slot = 0;
};

/// One volume's shear-warp factorisation for this frame and its base-plane image.
struct VolumeView {
  const VolumeInstance* instance = nullptr;
  std::shared_ptr<const ClassifiedVolume> classified;
  glm::dmat4 indexToWorld{1.0}, worldToIndex{1.0};
  glm::dmat3 linear{1.0}, gradientToWorld{1.0};
  glm::ivec3 dims{0};  ///< unpermuted
  int axis = 2;
  bool parallel = false;
  int dir = 1;            ///< slices are visited k = kFirst, kFirst + dir, …
  int kFirst = 0;         ///< the base plane's slice
  int count = 0;          ///< slices visited
  glm::dvec3 eye{0.0};    ///< perspective: the eye in permuted index coordinates
  glm::dvec2 shear{0.0};  ///< parallel: i and j change per unit k along a ray
  double centreDepth = 0.0;
  double unitDistance = 1.0;
  std::vector<ShadingLight> lights;
  // The base plane: pixel (x, y) has its centre at u0 + x·delta, v0 + y·delta.
  double u0 = 0.0, v0 = 0.0, delta = 1.0;
  int width = 0, height = 0;
  std::vector<glm::vec4> image;  ///< rgb: composited colour, a: transmittance
  /// Per base-plane row, the partial integrals its pixels record, by column and position.
  std::vector<std::vector<PartialQuery>> queries;
  /// The recorded partials (rgb colour, a transmittance), four per surface fragment inside
  /// the box: the base-plane pixels around its ray.
  std::vector<glm::vec4> partials;

  /// Index-space (permuted) line of base-plane point (u, v): origin at k = kFirst, direction
  /// per unit k.
  std::pair<glm::dvec3, glm::dvec3> line(double u, double v) const {
    glm::dvec3 p(u, v, kFirst);
    if (parallel) return {p, glm::dvec3(shear, 1.0)};
    return {p, (p - eye) / (kFirst - eye.z)};
  }
  /// Base-plane point of a world ray from the eye, or nothing when it misses the plane.
  bool project(const glm::dvec3& eyeWorld, const glm::dvec3& ray, double cosTheta,
               glm::dvec2& uv) const {
    if (parallel) {
      if (!(cosTheta > 0.0)) return false;
      glm::dvec3 q = permute(
          glm::dvec3(worldToIndex * glm::dvec4(eyeWorld + ray * (centreDepth / cosTheta), 1.0)),
          axis);
      uv = glm::dvec2(q) - (q.z - kFirst) * shear;
      return true;
    }
    glm::dvec3 r = permute(glm::dvec3(worldToIndex * glm::dvec4(ray, 0.0)), axis);
    double t = (kFirst - eye.z) / r.z;
    if (!(t > 0.0) || !std::isfinite(t)) return false;
    uv = glm::dvec2(eye) + t * glm::dvec2(r);
    return true;
  }
  bool contains(const glm::dvec3& world) const {
    glm::dvec3 p = glm::dvec3(worldToIndex * glm::dvec4(world, 1.0));
    for (int a = 0; a < 3; ++a)
      if (!(p[a] >= -0.5 && p[a] <= dims[a] - 0.5)) return false;
    return true;
  }
};

struct Frame {
  const RenderList* list = nullptr;
  int width = 0, height = 0;
  glm::dmat4 clipToWorld{1.0};
  glm::dvec3 eye{0.0}, forward{0.0, 0.0, -1.0};
  double nearDistance = 0.1, farDistance = 1000.0;
  std::unique_ptr<SurfaceTracer> tracer;
  std::vector<PreparedClipRegion> clips;
  std::vector<VolumeView> views;
  int threads = 1;
};

bool finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

/// The first volume whose box holds the point (it composites surfaces there), or −1.
int owner(const Frame& frame, const glm::dvec3& world) {
  for (size_t v = 0; v < frame.views.size(); ++v)
    if (frame.views[v].contains(world)) return static_cast<int>(v);
  return -1;
}

/// Runs body(row) for rows 0 … rows − 1 on the frame's threads; each thread gets its own
/// scratch of type S.
template <class S, class F>
void parallelRows(int rows, int threads, F body) {
  std::atomic<int> nextRow{0};
  auto work = [&]() {
    S scratch;
    for (int row = nextRow++; row < rows; row = nextRow++) body(row, scratch);
  };
  threads = std::clamp(threads, 1, std::max(1, rows));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

/// Chooses the principal axis and places the base plane; false when nothing of the volume
/// is in front of the viewer.
bool factorise(const Frame& frame, VolumeView& view) {
  const VolumeData& data = *view.instance->data;
  glm::dvec3 centre = glm::dvec3(data.dims) * 0.5 - 0.5;
  glm::dvec3 centreWorld = glm::dvec3(view.indexToWorld * glm::dvec4(centre, 1.0));
  view.centreDepth = glm::dot(centreWorld - frame.eye, frame.forward);
  // As the reference: parallel rays only while the volume's centre is in front.
  view.parallel = !view.instance->perspective && view.centreDepth > 0.0;
  glm::dvec3 eyeIndex = glm::dvec3(view.worldToIndex * glm::dvec4(frame.eye, 1.0));
  if (view.parallel) {
    glm::dvec3 d = glm::dvec3(view.worldToIndex * glm::dvec4(frame.forward, 0.0));
    int c = 0;
    for (int a = 1; a < 3; ++a)
      if (std::abs(d[a]) > std::abs(d[c])) c = a;
    view.axis = c;
    view.dir = d[c] > 0.0 ? 1 : -1;
    glm::dvec3 q = permute(d, c);
    view.shear = glm::dvec2(q) / q.z;
  } else {
    // The axis along which the eye sees the centre most steeply, among those whose slabs the
    // eye is outside of (so every ray crosses the slices in one order); from inside the box,
    // the view direction's axis, with only the slices in front.
    glm::dvec3 toCentre = centre - eyeIndex;
    glm::dvec3 d = glm::dvec3(view.worldToIndex * glm::dvec4(frame.forward, 0.0));
    int c = -1;
    for (int a = 0; a < 3; ++a) {
      bool outside = eyeIndex[a] < -1.0 || eyeIndex[a] > data.dims[a];
      if (outside && (c < 0 || std::abs(toCentre[a]) > std::abs(toCentre[c]))) c = a;
    }
    if (c < 0) {
      c = 0;
      for (int a = 1; a < 3; ++a)
        if (std::abs(d[a]) > std::abs(d[c])) c = a;
      view.dir = d[c] > 0.0 ? 1 : -1;
    } else {
      view.dir = toCentre[c] > 0.0 ? 1 : -1;
    }
    view.axis = c;
    view.eye = permute(eyeIndex, c);
  }
  int nk = data.dims[view.axis];
  if (view.parallel) {
    view.kFirst = view.dir > 0 ? 0 : nk - 1;
    view.count = nk;
  } else if (view.dir > 0) {
    view.kFirst = std::max(0, static_cast<int>(std::ceil(view.eye.z + 0.5)));
    view.count = nk - view.kFirst;
  } else {
    view.kFirst = std::min(nk - 1, static_cast<int>(std::floor(view.eye.z - 0.5)));
    view.count = view.kFirst + 1;
  }
  if (view.count <= 0) return false;

  // The footprint of the box's corners (or, from inside, of its part beyond the base plane).
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  glm::ivec3 n(data.dims[(view.axis + 1) % 3], data.dims[(view.axis + 2) % 3], nk);
  for (int corner = 0; corner < 8; ++corner) {
    glm::dvec3 q((corner & 1) ? n.x - 0.5 : -0.5, (corner & 2) ? n.y - 0.5 : -0.5,
                 (corner & 4) ? n.z - 0.5 : -0.5);
    glm::dvec2 uv;
    if (view.parallel) {
      uv = glm::dvec2(q) - (q.z - view.kFirst) * view.shear;
    } else {
      if ((q.z - view.kFirst) * view.dir < 0.0 && (q.z - view.eye.z) * view.dir < 0.5)
        q.z = view.kFirst;
      uv = glm::dvec2(view.eye) + (glm::dvec2(q) - glm::dvec2(view.eye)) *
                                      ((view.kFirst - view.eye.z) / (q.z - view.eye.z));
    }
    lo = glm::min(lo, uv);
    hi = glm::max(hi, uv);
  }
  // Only what the image can show: the frustum's corner rays on the base plane.
  glm::dvec2 flo(INFINITY), fhi(-INFINITY);
  bool framed = true;
  for (int corner = 0; corner < 4 && framed; ++corner) {
    glm::dvec4 p = frame.clipToWorld *
                   glm::dvec4((corner & 1) ? 1.0 : -1.0, (corner & 2) ? 1.0 : -1.0, 1.0, 1.0);
    glm::dvec3 ray = glm::normalize(glm::dvec3(p) / p.w - frame.eye);
    glm::dvec2 uv;
    framed = view.project(frame.eye, ray, glm::dot(ray, frame.forward), uv);
    flo = glm::min(flo, uv);
    fhi = glm::max(fhi, uv);
  }
  if (framed) {
    lo = glm::max(lo, flo - 2.0);
    hi = glm::min(hi, fhi + 2.0);
    // Where a voxel covers more than kMaxMagnification image pixels (a viewer at or in the
    // volume, a narrow field of view) the base plane gets finer: at one pixel per voxel, a
    // base plane a voxel from the eye would hold the whole image in a pixel or two.
    double perPixel = glm::length(fhi - flo) / std::hypot(frame.width, frame.height);
    if (perPixel > 0.0) view.delta = std::min(view.delta, kMaxMagnification * perPixel);
  }
  if (!(lo.x <= hi.x && lo.y <= hi.y) || !std::isfinite(lo.x + lo.y + hi.x + hi.y)) return false;
  for (;;) {
    // Pixel centres inside the footprint, and one empty pixel around them.
    double x0 = std::ceil(lo.x / view.delta) - 1.0, x1 = std::floor(hi.x / view.delta) + 1.0;
    double y0 = std::ceil(lo.y / view.delta) - 1.0, y1 = std::floor(hi.y / view.delta) + 1.0;
    if (x1 - x0 < kMaxBaseSide && y1 - y0 < kMaxBaseSide) {
      view.u0 = x0 * view.delta;
      view.v0 = y0 * view.delta;
      view.width = static_cast<int>(x1 - x0) + 1;
      view.height = static_cast<int>(y1 - y0) + 1;
      return true;
    }
    view.delta *= 2.0;
  }
}

/// Per-thread space for compositing one base-plane row.
struct RowScratch {
  std::vector<glm::vec3> color;
  std::vector<float> transmittance;
  std::vector<float> pathScale;  ///< κ to optical depth per slice: path length / unitDistance
  std::vector<glm::dvec3> worldBase, worldStep;  ///< world point at slice kFirst, per unit k
  std::vector<double> nearM;  ///< where the near plane crosses the line, in slice positions m
  std::vector<uint32_t> queryBegin, queryEnd;  ///< each pixel's queries in the row's list
  std::vector<double> crossings;
  LivePixels live;
};

/// The share of the segment `along` (t from 0 to 1) that the instance's clip regions keep:
/// cut where it crosses their shapes, each piece kept or not at its middle, so that a clip
/// boundary inside a slice's slab removes only its part (as the reference's steps split there).
double keptShare(const Frame& frame, const VolumeInstance& instance, const Ray& along,
                 std::vector<double>& ts) {
  ts.assign({0.0, 1.0});
  for (uint32_t r : instance.clipRegions)
    if (r < frame.clips.size()) frame.clips[r].crossings(along, 0.0, 1.0, ts);
  std::sort(ts.begin(), ts.end());
  double kept = 0.0;
  for (size_t i = 0; i + 1 < ts.size(); ++i) {
    if (!(ts[i + 1] > ts[i])) continue;
    glm::dvec3 middle = along.origin + 0.5 * (ts[i] + ts[i + 1]) * along.direction;
    bool keeps = true;
    for (uint32_t r : instance.clipRegions)
      if (r < frame.clips.size() && !frame.clips[r].keeps(middle)) keeps = false;
    if (keeps) kept += ts[i + 1] - ts[i];
  }
  return kept;
}

/// Composites one row of a volume's base plane, slice by slice, front to back, recording the
/// partial integrals its queries ask for on the way.
void compositeRow(const Frame& frame, VolumeView& view, int y, RowScratch& s) {
  const ClassifiedVolume& cv = *view.classified;
  const VolumeInstance& instance = *view.instance;
  int w = view.width;
  auto W = static_cast<size_t>(w);
  s.color.assign(W, glm::vec3(0.0f));
  s.transmittance.assign(W, 1.0f);
  s.pathScale.resize(W);
  s.worldBase.resize(W);
  s.worldStep.resize(W);
  s.nearM.assign(W, -INFINITY);
  const std::vector<PartialQuery>& queries = view.queries[static_cast<size_t>(y)];
  s.queryBegin.assign(W, 0);
  s.queryEnd.assign(W, 0);
  for (uint32_t q = 0; q < queries.size();) {
    auto X = static_cast<size_t>(queries[q].x);
    s.queryBegin[X] = q;
    while (q < queries.size() && static_cast<size_t>(queries[q].x) == X) ++q;
    s.queryEnd[X] = q;
  }
  s.live.reset(w);
  double v = view.v0 + y * view.delta;
  const Fog& fog = frame.list->fog;
  bool perSamplePoint =
      fog.visibilityRange > 0.0f || !instance.clipRegions.empty() || instance.material.has_value();
  for (int x = 0; x < w; ++x) {
    auto [origin, step] = view.line(view.u0 + x * view.delta, v);
    glm::dvec3 base = glm::dvec3(view.indexToWorld * glm::dvec4(unpermute(origin, view.axis), 1.0));
    glm::dvec3 perK = view.linear * unpermute(step, view.axis);
    auto X = static_cast<size_t>(x);
    s.worldBase[X] = base;
    s.worldStep[X] = perK;
    s.pathScale[X] = static_cast<float>(glm::length(perK) / view.unitDistance);
    double z0 = glm::dot(base - frame.eye, frame.forward), dz = glm::dot(perK, frame.forward);
    if (!(dz * view.dir > 0.0)) continue;
    // Perspective rays start at the near plane, as the reference's do; with the eye in or
    // just outside the box the first slices lie before it.
    if (!view.parallel) s.nearM[X] = (frame.nearDistance - z0) / (dz * view.dir);
  }

  // Composites `depth` (a share of one slice's optical depth) of colour c at pixel x.
  auto absorb = [&](size_t x, float depth, const glm::vec3& c) {
    float alpha = 1.0f - std::exp(-depth);
    s.color[x] += s.transmittance[x] * alpha * c;
    s.transmittance[x] *= 1.0f - alpha;
  };
  auto record = [&](size_t x, const PartialQuery& q) {
    view.partials[q.slot] = glm::vec4(s.color[x], s.transmittance[x]);
  };
  const Voxel* voxels = cv.voxels.data();
  int ni = cv.dims.x, nj = cv.dims.y;
  for (int m = 0; m < view.count; ++m) {
    int k = view.kFirst + view.dir * m;
    double dk = k - view.kFirst;
    double j, a, b;  // row j, and i = a + b·x along it
    if (view.parallel) {
      j = v + view.shear.y * dk;
      a = view.u0 + view.shear.x * dk;
      b = view.delta;
    } else {
      double f = (k - view.eye.z) / (view.kFirst - view.eye.z);
      j = view.eye.y + (v - view.eye.y) * f;
      a = view.eye.x + (view.u0 - view.eye.x) * f;
      b = view.delta * f;
    }
    if (!(j >= -0.5 && j <= nj - 0.5) || !(b > 0.0)) continue;
    double jc = std::clamp(j, 0.0, nj - 1.0);
    int j0 = std::min(static_cast<int>(jc), nj - 1), j1 = std::min(j0 + 1, nj - 1);
    auto fj = static_cast<float>(jc - j0);
    RowCursor rows[2];
    for (int r = 0; r < 2; ++r) {
      size_t row =
          static_cast<size_t>(k) * static_cast<size_t>(nj) + static_cast<size_t>(r ? j1 : j0);
      rows[r] = {cv.runs.data() + cv.rowRuns[row], cv.runs.data() + cv.rowRuns[row + 1], voxels,
                 cv.gradients.empty() ? nullptr : cv.gradients.data()};
    }
    if (rows[0].run == rows[0].end && rows[1].run == rows[1].end) continue;
    auto toPixel = [&](double f) { return static_cast<int>(std::clamp(f, -1.0, double(w))); };
    int xa = std::max(0, toPixel(std::ceil((-0.5 - a) / b)));
    int xb = std::min(w - 1, toPixel(std::floor((ni - 0.5 - a) / b)));
    for (int x = xa; x <= xb;) {
      x = s.live.find(x);
      if (x > xb) break;
      double ic = std::clamp(a + b * x, 0.0, ni - 1.0);
      int i0 = std::min(static_cast<int>(ic), ni - 1), i1 = std::min(i0 + 1, ni - 1);
      auto fi = static_cast<float>(ic - i0);
      rows[0].seek(i0);
      rows[1].seek(i0);
      Footprint fp;
      fp.at[0] = rows[0].find(i0);
      fp.at[1] = rows[0].find(i1);
      fp.at[2] = rows[1].find(i0);
      fp.at[3] = rows[1].find(i1);
      if (fp.at[0] < 0 && fp.at[1] < 0 && fp.at[2] < 0 && fp.at[3] < 0) {
        // A transparent run: jump to the first pixel whose footprint reaches a voxel again.
        int next = std::min(rows[0].next(i0 + 1), rows[1].next(i0 + 1));
        if (next == INT_MAX) break;
        x = std::max(x + 1, toPixel(std::ceil((next - 1 - a) / b)));
        continue;
      }
      fp.w[0] = (1.0f - fi) * (1.0f - fj);
      fp.w[1] = fi * (1.0f - fj);
      fp.w[2] = (1.0f - fi) * fj;
      fp.w[3] = fi * fj;
      float kappa = 0.0f;
      glm::vec3 emission(0.0f), gradient(0.0f);
      for (int c = 0; c < 4; ++c) {
        if (fp.at[c] < 0) continue;
        const Voxel& vox = voxels[fp.at[c]];
        kappa += fp.w[c] * vox.kappa;
        emission += fp.w[c] * vox.emission;
        if (rows[0].gradients) gradient += fp.w[c] * cv.gradients[static_cast<size_t>(fp.at[c])];
      }
      auto X = static_cast<size_t>(x);
      if (!(kappa > 0.0f)) {  // only zero-weight voxels are stored ones
        ++x;
        continue;
      }
      glm::vec3 color = emission / kappa;
      double kept = 1.0;
      if (perSamplePoint) {
        glm::dvec3 world = s.worldBase[X] + dk * s.worldStep[X];
        if (!instance.clipRegions.empty())
          kept = keptShare(
              frame, instance,
              {world - 0.5 * s.worldStep[X] * double(view.dir), s.worldStep[X] * double(view.dir)},
              s.crossings);
        glm::dvec3 toViewer = view.parallel ? -frame.forward : glm::normalize(frame.eye - world);
        glm::dvec3 lit(color);
        if (instance.material) {
          glm::dvec3 g = view.gradientToWorld * glm::dvec3(gradient);
          double len = glm::length(g);
          if (len > 0.0) {
            glm::dvec3 normal = g / len;
            if (glm::dot(normal, toViewer) < 0.0) normal = -normal;  // two-sided
            lit = glm::clamp(
                vrmlLighting(view.lights, *instance.material, lit, world, normal, toViewer), 0.0,
                1.0);
          }
        }
        if (fog.visibilityRange > 0.0f)
          lit =
              glm::mix(glm::dvec3(fog.color), lit, fogFactor(fog, glm::length(world - frame.eye)));
        color = glm::vec3(lit);
      }
      float depth = kappa * s.pathScale[X] * static_cast<float>(kept);
      // Partials asked for before or inside this slice's slab split it at their position.
      double start = std::max(m - 0.5, s.nearM[X]);
      if (start >= m + 0.5) {
        ++x;
        continue;
      }
      for (uint32_t& q = s.queryBegin[X]; q < s.queryEnd[X] && queries[q].m <= m + 0.5; ++q) {
        double at = std::max(queries[q].m, start);
        absorb(X, depth * static_cast<float>(at - start), color);
        start = at;
        record(X, queries[q]);
      }
      absorb(X, depth * static_cast<float>(m + 0.5 - start), color);
      if (s.transmittance[X] < kOpaqueTransmittance) s.live.kill(x);
      ++x;
    }
  }
  for (int x = 0; x < w; ++x) {
    auto X = static_cast<size_t>(x);
    for (uint32_t q = s.queryBegin[X]; q < s.queryEnd[X]; ++q) record(X, queries[q]);
    view.image[static_cast<size_t>(y) * W + X] = glm::vec4(s.color[X], s.transmittance[X]);
  }
}

/// The four base-plane pixels a bilinear lookup at continuous pixel coordinates reads,
/// clamped to the edge (whose pixels are empty), and their weights.
struct BaseFootprint {
  glm::ivec2 at[4];
  float w[4];
};
BaseFootprint baseFootprint(const VolumeView& view, double fx, double fy) {
  fx = std::clamp(fx, 0.0, view.width - 1.0);
  fy = std::clamp(fy, 0.0, view.height - 1.0);
  int x0 = std::min(static_cast<int>(fx), view.width - 1),
      y0 = std::min(static_cast<int>(fy), view.height - 1);
  int x1 = std::min(x0 + 1, view.width - 1), y1 = std::min(y0 + 1, view.height - 1);
  auto tx = static_cast<float>(fx - x0), ty = static_cast<float>(fy - y0);
  return {{{x0, y0}, {x1, y0}, {x0, y1}, {x1, y1}},
          {(1.0f - tx) * (1.0f - ty), tx * (1.0f - ty), (1.0f - tx) * ty, tx * ty}};
}

/// Bilinear lookup in a base-plane image at continuous pixel coordinates.
glm::vec4 sampleBase(const VolumeView& view, double fx, double fy) {
  BaseFootprint fp = baseFootprint(view, fx, fy);
  glm::vec4 sum(0.0f);
  for (int c = 0; c < 4; ++c)
    sum += fp.w[c] * view.image[static_cast<size_t>(fp.at[c].y) * static_cast<size_t>(view.width) +
                                static_cast<size_t>(fp.at[c].x)];
  return sum;
}

/// The eye depth at which the pixel ray's volume line enters the view's box (sort key).
double entryDepth(const Frame& frame, const VolumeView& view, const glm::dvec3& ray,
                  double cosTheta) {
  glm::dvec3 o, d;
  if (view.parallel) {
    o = frame.eye + ray * (view.centreDepth / cosTheta) - view.centreDepth * frame.forward;
    d = frame.forward;
  } else {
    o = frame.eye;
    d = ray * (1.0 / cosTheta);
  }
  // With d's eye depth 1 per unit t, t is the eye depth.
  glm::dvec3 oi = glm::dvec3(view.worldToIndex * glm::dvec4(o, 1.0));
  glm::dvec3 di = glm::dvec3(view.worldToIndex * glm::dvec4(d, 0.0));
  double t0 = -INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (di[a] == 0.0) continue;
    double p = (-0.5 - oi[a]) / di[a], q = (view.dims[a] - 0.5 - oi[a]) / di[a];
    t0 = std::max(t0, std::min(p, q));
  }
  return glm::dot(o - frame.eye, frame.forward) + t0;
}

/// A surface fragment on a final pixel's ray. One inside a volume's box (`view` ≥ 0, where
/// its ray meets the base plane at pixel coordinates `at`) is composited in the final image
/// between that volume's partial integrals in front of and behind it, which the four
/// base-plane pixels around its ray record at its slice position m, from `slot` on.
struct RayFragment {
  double depth = 0.0;  ///< eye depth
  glm::vec3 color{0.0f};
  float alpha = 0.0f;
  int view = -1;
  glm::dvec2 at{0.0};
  double m = 0.0;
  uint32_t slot = 0;
};

/// A final pixel's ray and the surface fragments on it, in depth order.
struct PixelTrace {
  glm::dvec3 ray{0.0, 0.0, -1.0};
  double cosTheta = 1.0;
  std::vector<RayFragment> fragments;
};

struct PixelScratch {
  std::vector<BvhHit> hits;
  std::vector<SurfaceFragment> traced;
  std::vector<std::pair<double, glm::vec4>> layers;  ///< depth, (colour, transmittance)
};

/// Where the view's base plane shows the pixel ray: continuous base-plane pixel coordinates,
/// or none.
std::optional<glm::dvec2> baseAt(const Frame& frame, const VolumeView& view, const PixelTrace& p) {
  glm::dvec2 uv;
  if (!view.project(frame.eye, p.ray, p.cosTheta, uv)) return std::nullopt;
  glm::dvec2 f((uv.x - view.u0) / view.delta, (uv.y - view.v0) / view.delta);
  if (!(f.x > -1.0 && f.x < view.width && f.y > -1.0 && f.y < view.height)) return std::nullopt;
  return f;
}

/// Pixel (x, y)'s ray and its surface fragments, each inside a view's box placed along that
/// view's slices; writes the depth of the opaque one ending it.
void tracePixel(const Frame& frame, int x, int y, PixelTrace& out, PixelScratch& s, float* depth) {
  double ndcX = 2.0 * (x + 0.5) / frame.width - 1.0;
  double ndcY = 1.0 - 2.0 * (y + 0.5) / frame.height;
  glm::dvec4 p = frame.clipToWorld * glm::dvec4(ndcX, ndcY, 1.0, 1.0);
  out.ray = glm::normalize(glm::dvec3(p) / p.w - frame.eye);
  out.cosTheta = glm::dot(out.ray, frame.forward);
  out.fragments.clear();
  if (frame.tracer->empty()) return;
  bool opaque = frame.tracer->trace({frame.eye, out.ray}, frame.nearDistance / out.cosTheta,
                                    frame.farDistance / out.cosTheta, s.hits, s.traced);
  if (depth && opaque) *depth = static_cast<float>(s.traced.back().t * out.cosTheta);
  for (const SurfaceFragment& f : s.traced) {
    RayFragment r{f.t * out.cosTheta, glm::vec3(f.color), static_cast<float>(f.alpha)};
    glm::dvec3 world = frame.eye + f.t * out.ray;
    int v = owner(frame, world);
    std::optional<glm::dvec2> at;
    if (v >= 0) at = baseAt(frame, frame.views[static_cast<size_t>(v)], out);
    if (at) {
      const VolumeView& view = frame.views[static_cast<size_t>(v)];
      r.view = v;
      r.at = *at;
      // The fragment's slice position on the line through its base-plane point, as the base
      // plane's pixels count theirs.
      auto [origin, step] = view.line(view.u0 + at->x * view.delta, view.v0 + at->y * view.delta);
      glm::dvec3 base =
          glm::dvec3(view.indexToWorld * glm::dvec4(unpermute(origin, view.axis), 1.0));
      glm::dvec3 perK = view.linear * unpermute(step, view.axis);
      double z0 = glm::dot(base - frame.eye, frame.forward), dz = glm::dot(perK, frame.forward);
      r.m = (r.depth - z0) / dz * view.dir;
    }
    out.fragments.push_back(r);
  }
}

/// The final pixel: surfaces outside every box and the warped base planes, in depth order;
/// a base plane's surfaces composited between its partial integrals, at the pixel's own
/// fragments' depths.
glm::vec3 warpPixel(const Frame& frame, const PixelTrace& p, PixelScratch& s) {
  s.layers.clear();
  for (const RayFragment& f : p.fragments)
    if (f.view < 0) s.layers.push_back({f.depth, glm::vec4(f.color * f.alpha, 1.0f - f.alpha)});
  for (size_t v = 0; v < frame.views.size(); ++v) {
    const VolumeView& view = frame.views[v];
    std::optional<glm::dvec2> at = baseAt(frame, view, p);
    if (!at) continue;
    glm::vec4 whole = sampleBase(view, at->x, at->y);
    // The volume in pieces between its fragments: piece i adds (C(m_i+1) − C(m_i)) behind
    // the fragments in front of it, C the partial colour the base plane composited up to m.
    glm::vec3 color(0.0f), before(0.0f);
    float through = 1.0f;  // the fragments' own transmittance so far
    for (const RayFragment& f : p.fragments) {
      if (f.view != static_cast<int>(v)) continue;
      BaseFootprint fp = baseFootprint(view, f.at.x, f.at.y);
      glm::vec4 partial(0.0f);
      for (int c = 0; c < 4; ++c) partial += fp.w[c] * view.partials[f.slot + c];
      color += through * (glm::vec3(partial) - before) + through * partial.a * f.alpha * f.color;
      through *= 1.0f - f.alpha;
      before = glm::vec3(partial);
    }
    color += through * (glm::vec3(whole) - before);
    s.layers.push_back(
        {entryDepth(frame, view, p.ray, p.cosTheta), glm::vec4(color, through * whole.a)});
  }
  std::stable_sort(s.layers.begin(), s.layers.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  glm::vec3 color(0.0f);
  float transmittance = 1.0f;
  for (const auto& [z, layer] : s.layers) {
    color += transmittance * glm::vec3(layer);
    transmittance *= layer.a;
  }
  return color + transmittance * glm::vec3(backgroundColor(frame.list->background, p.ray));
}

/// Checks a volume as the reference does: voxels all present, placement invertible.
bool usable(const VolumeInstance& instance) {
  const VolumeData* data = instance.data.get();
  if (!data || !data->voxels || instance.slice >= 0) return false;
  if (data->dims.x <= 0 || data->dims.y <= 0 || data->dims.z <= 0) return false;
  double count = static_cast<double>(data->dims.x) * data->dims.y * data->dims.z;
  if (count * static_cast<double>(voxelSize(data->type)) >
      static_cast<double>(data->voxels->size()))
    return false;
  glm::dmat4 m(instance.indexToWorld);
  double det = glm::determinant(glm::dmat3(m));
  return finite(m) && det != 0.0 && std::isfinite(det);
}

}  // namespace

struct ShearWarpCache::Impl {
  using Key = std::tuple<uint64_t, const VolumeData*, uint64_t, int>;
  std::mutex mutex;
  std::map<Key, std::shared_ptr<const ClassifiedVolume>> entries;
  size_t builds = 0;
};

ShearWarpCache::ShearWarpCache() : impl_(std::make_unique<Impl>()) {}
ShearWarpCache::~ShearWarpCache() = default;

size_t ShearWarpCache::builds() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->builds;
}

size_t ShearWarpCache::size() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->entries.size();
}

RgbaImage renderShearWarp(const RenderList& list, int width, int height,
                          const ShearWarpOptions& options, ShearWarpCache* cache) {
  if (width <= 0 || height <= 0) return {};
  Frame frame;
  frame.list = &list;
  frame.width = width;
  frame.height = height;
  const Camera& camera = list.camera;
  frame.clipToWorld = glm::inverse(glm::dmat4(camera.projectionMatrix(width, height)) *
                                   glm::dmat4(camera.viewMatrix()));
  frame.eye = glm::dvec3(camera.position);
  frame.forward =
      glm::normalize(glm::dvec3(glm::mat3_cast(camera.orientation) * glm::vec3(0, 0, -1)));
  frame.nearDistance = camera.nearDistance;
  frame.farDistance = camera.farDistance;
  frame.tracer = std::make_unique<SurfaceTracer>(list, width, height);
  for (const ClipRegion& region : list.clipRegions) frame.clips.emplace_back(region);
  frame.threads = options.threads > 0
                      ? options.threads
                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  ShearWarpCache local;
  ShearWarpCache::Impl& store = *(cache ? cache : &local)->impl_;
  std::lock_guard lock(store.mutex);
  std::map<ShearWarpCache::Impl::Key, std::shared_ptr<const ClassifiedVolume>> used;
  double oversample =
      options.oversample >= 1.0f && std::isfinite(options.oversample) ? options.oversample : 1.0;
  for (const VolumeInstance& instance : list.volumes) {
    if (!usable(instance)) continue;
    VolumeView view;
    view.instance = &instance;
    view.indexToWorld = glm::dmat4(instance.indexToWorld);
    view.worldToIndex = glm::inverse(view.indexToWorld);
    view.linear = glm::dmat3(view.indexToWorld);
    view.gradientToWorld = glm::transpose(glm::inverse(view.linear));
    view.dims = instance.data->dims;
    double spacing = std::min(
        {glm::length(view.linear[0]), glm::length(view.linear[1]), glm::length(view.linear[2])});
    view.unitDistance =
        instance.unitDistanceWorld > 0.0f && std::isfinite(instance.unitDistanceWorld)
            ? static_cast<double>(instance.unitDistanceWorld)
            : spacing;
    view.lights = lightsFor(list, instance.scopedLights);
    view.delta = 1.0 / oversample;
    if (!factorise(frame, view)) continue;
    double extinctionScale = instance.extinctionScale();
    ShearWarpCache::Impl::Key key{instance.id, instance.data.get(),
                                  classificationHash(instance, extinctionScale), view.axis};
    auto found = store.entries.find(key);
    if (found == store.entries.end()) {
      found = store.entries.emplace(key, classify(instance, view.axis, extinctionScale)).first;
      ++store.builds;
    }
    view.classified = found->second;
    used.insert(*found);
    frame.views.push_back(std::move(view));
  }
  // Keep every axis of the volumes this frame drew (the viewer may turn back), drop the rest.
  for (auto it = store.entries.begin(); it != store.entries.end();) {
    bool keep = std::any_of(used.begin(), used.end(), [&](const auto& u) {
      return std::get<0>(u.first) == std::get<0>(it->first) &&
             std::get<1>(u.first) == std::get<1>(it->first) &&
             std::get<2>(u.first) == std::get<2>(it->first);
    });
    it = keep ? std::next(it) : store.entries.erase(it);
  }

  RgbaImage image(width, height, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  if (options.depth) {
    options.depth->width = width;
    options.depth->height = height;
    options.depth->depth.assign(image.pixels.size(), std::numeric_limits<float>::infinity());
  }
  // Each pixel's surfaces first: those inside a box ask its base plane for the partial
  // integrals around them.
  std::vector<PixelTrace> traces(image.pixels.size());
  parallelRows<PixelScratch>(height, frame.threads, [&](int y, PixelScratch& s) {
    for (int x = 0; x < width; ++x)
      tracePixel(
          frame, x, y,
          traces[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)], s,
          options.depth ? &options.depth->at(x, y) : nullptr);
  });
  for (VolumeView& view : frame.views) view.queries.resize(static_cast<size_t>(view.height));
  for (PixelTrace& trace : traces)
    for (RayFragment& f : trace.fragments) {
      if (f.view < 0) continue;
      VolumeView& view = frame.views[static_cast<size_t>(f.view)];
      f.slot = static_cast<uint32_t>(view.partials.size());
      view.partials.resize(view.partials.size() + 4, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
      BaseFootprint fp = baseFootprint(view, f.at.x, f.at.y);
      for (uint32_t c = 0; c < 4; ++c)
        view.queries[static_cast<size_t>(fp.at[c].y)].push_back({fp.at[c].x, f.m, f.slot + c});
    }
  for (size_t v = 0; v < frame.views.size(); ++v) {
    VolumeView& view = frame.views[v];
    for (auto& row : view.queries)
      std::sort(row.begin(), row.end(), [](const PartialQuery& a, const PartialQuery& b) {
        return std::pair(a.x, a.m) < std::pair(b.x, b.m);
      });
    view.image.assign(static_cast<size_t>(view.width) * static_cast<size_t>(view.height),
                      glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
    // Rows are independent: each composites all slices for its own pixels.
    parallelRows<RowScratch>(view.height, frame.threads,
                             [&](int y, RowScratch& s) { compositeRow(frame, view, y, s); });
  }
  if (options.intermediate) {
    *options.intermediate = {};
    if (!frame.views.empty()) {
      const VolumeView& view = frame.views.front();
      RgbaImage base(view.width, view.height);
      for (size_t i = 0; i < base.pixels.size(); ++i)
        base.pixels[i] = glm::vec4(glm::vec3(view.image[i]), 1.0f - view.image[i].a);
      *options.intermediate = std::move(base);
    }
  }

  auto shown = std::find_if(frame.views.begin(), frame.views.end(),
                            [](const VolumeView& view) { return view.instance->intermediate; });
  if (shown != frame.views.end()) {
    // The sheared base-plane image stretched over the output, over the background ahead.
    glm::vec3 behind(backgroundColor(list.background, frame.forward));
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        glm::vec4 c = sampleBase(*shown, (x + 0.5) * shown->width / width - 0.5,
                                 (y + 0.5) * shown->height / height - 0.5);
        image.at(x, y) = glm::vec4(glm::vec3(c) + c.a * behind, 1.0f);
      }
    return image;
  }
  parallelRows<PixelScratch>(height, frame.threads, [&](int y, PixelScratch& s) {
    for (int x = 0; x < width; ++x)
      image.at(x, y) = glm::vec4(
          warpPixel(
              frame,
              traces[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)],
              s),
          1.0f);
  });
  return image;
}

}  // namespace volscene
