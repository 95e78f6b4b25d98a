#pragma once

// Scenes whose pixels have a closed form, shared by the methods' analytic tests: volumes of
// one value filling boxes, flat quads in front of or inside them, and analytic clip shapes;
// AnalyticScene evaluates the compositing rule of SPEC §5 exactly along any pixel's ray.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/cpu/reference.h"
#include "render/image.h"
#include "runtime/render_list.h"

namespace volscene {

/// A square facing +z at depth z.
inline SurfaceBatch quad(float half, float z, glm::vec4 color) {
  auto mesh = std::make_shared<Mesh>();
  mesh->positions = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
  mesh->colors.assign(4, color);
  mesh->indices = {0, 1, 2, 0, 2, 3};
  mesh->solid = false;
  SurfaceBatch batch;
  batch.mesh = mesh;
  batch.material.lit = false;
  return batch;
}

/// A uint8 volume of one value, filling lo .. hi, classified to `color` and `alpha` per
/// `unit` world units.
inline VolumeInstance constantBox(glm::vec3 lo, glm::vec3 hi, glm::vec3 color, float alpha,
                                  float unit, glm::ivec3 dims = {4, 4, 8}) {
  auto data = std::make_shared<VolumeData>();
  data->dims = dims;
  data->valueRange = glm::dvec2(200.0);
  data->voxels = makeOwnedVoxels(
      std::vector<std::byte>(static_cast<size_t>(dims.x * dims.y * dims.z), std::byte{200}));
  VolumeInstance v;
  v.data = data;
  glm::vec3 voxel = (hi - lo) / glm::vec3(dims);
  v.indexToWorld = glm::scale(glm::translate(glm::mat4(1.0f), lo + 0.5f * voxel), voxel);
  v.valueRange = {0.0f, 255.0f};
  v.transfer.color = {color, color};
  v.transfer.opacity = {alpha, alpha};
  v.unitDistanceWorld = unit;
  return v;
}

/// A scene and the closed form of its centre pixel (an odd image's centre ray is the view
/// axis) and of that pixel's depth (+∞ when no opaque surface ends the ray).
struct AnalyticCase {
  RenderList list;
  glm::dvec3 centre{0.0};
  float depth = std::numeric_limits<float>::infinity();
};

/// The camera at z = 10 looking down −z; a box 6 wide and 2 deep around the origin of colour
/// (0.9, 0.5, 0.2), opacity 0.3 per 0.5 units; and a quad across the axis at depth z of
/// colour q and opacity `opacity`. The volume in front of the quad, the quad "over", the
/// volume behind unless the quad is opaque.
inline AnalyticCase quadInsideConstantBox(float z, float opacity) {
  const glm::vec3 color(0.9f, 0.5f, 0.2f), q(0.1f, 0.8f, 0.3f);
  AnalyticCase out;
  out.list.camera.fieldOfView = 0.5f;
  out.list.volumes.push_back(constantBox({-3, -3, -1}, {3, 3, 1}, color, 0.3f, 0.5f, {6, 6, 8}));
  out.list.surfaces.push_back(quad(1.0f, z, glm::vec4(q, opacity)));
  double sigma = -std::log(1.0 - 0.3) / 0.5;
  double front = std::exp(-sigma * (1.0 - z)), back = std::exp(-sigma * (1.0 + z));
  glm::dvec3 c(color), dq(q), a(opacity);
  out.centre = c * (1.0 - front) + front * (a * dq + (1.0 - a) * c * (1.0 - back));
  if (opacity >= 1.0f) out.depth = 10.0f - z;
  return out;
}

/// Checks an odd-sized image's centre pixel and depth against the case's closed form, the
/// colour within `tolerance`.
inline void expectCentre(const RgbaImage& image, const DepthImage& depth, const AnalyticCase& scene,
                         float tolerance) {
  int x = image.width / 2, y = image.height / 2;
  glm::vec3 got(image.at(x, y));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], scene.centre[k], tolerance) << "channel " << k;
  if (std::isinf(scene.depth))
    EXPECT_TRUE(std::isinf(depth.at(x, y))) << depth.at(x, y);
  else
    EXPECT_NEAR(depth.at(x, y), scene.depth, 1e-4f);
}

/// A constant volume filling the world box lo .. hi: colour `color`, opacity `alpha` per
/// `unit` world units, kept where each of its clip regions (indices into
/// AnalyticScene::clipRegions) keeps it; with a Material of `transparency` t, its extinction
/// scaled by 1 − t clamped to [0, 1] (SPEC §2).
struct AnalyticBox {
  glm::vec3 lo{-1.0f}, hi{1.0f};
  glm::vec3 color{1.0f};
  float alpha = 0.5f, unit = 1.0f;
  std::vector<uint32_t> clipRegions;
  std::optional<float> transparency;

  double sigma() const {
    double keep =
        transparency ? std::clamp(1.0 - static_cast<double>(*transparency), 0.0, 1.0) : 1.0;
    return -std::log(1.0 - static_cast<double>(alpha)) / unit * keep;
  }
  bool contains(glm::dvec3 p) const {
    return glm::all(glm::greaterThan(p, glm::dvec3(lo))) &&
           glm::all(glm::lessThan(p, glm::dvec3(hi)));
  }
};

/// An unlit rectangle `corner` + s·u + t·v (s, t in 0 .. 1, u ⟂ v) of colour and opacity
/// `color`, kept where each of its clip regions keeps it.
struct AnalyticQuad {
  glm::vec3 corner{-1.0f, -1.0f, 0.0f}, u{2.0f, 0.0f, 0.0f}, v{0.0f, 2.0f, 0.0f};
  glm::vec4 color{1.0f};
  std::vector<uint32_t> clipRegions;

  /// Where the ray meets it, if it does.
  std::optional<double> hit(glm::dvec3 origin, glm::dvec3 direction) const {
    glm::dvec3 du(u), dv(v), normal = glm::cross(du, dv);
    double facing = glm::dot(direction, normal);
    if (std::abs(facing) < 1e-12) return std::nullopt;
    double t = glm::dot(glm::dvec3(corner) - origin, normal) / facing;
    glm::dvec3 w = origin + t * direction - glm::dvec3(corner);
    double s = glm::dot(w, du) / glm::dot(du, du), r = glm::dot(w, dv) / glm::dot(dv, dv);
    if (s < 0.0 || s > 1.0 || r < 0.0 || r > 1.0) return std::nullopt;
    return t;
  }
};

/// Where a ray is inside an analytic clip shape (box, sphere or cylinder): its entry and
/// exit, or none.
inline std::optional<std::pair<double, double>> shapeInterval(const ClipShape& shape,
                                                              glm::dvec3 origin,
                                                              glm::dvec3 direction) {
  glm::dmat4 toShape(shape.worldToShape);
  glm::dvec3 o(toShape * glm::dvec4(origin, 1.0)), d(toShape * glm::dvec4(direction, 0.0));
  double t0 = -std::numeric_limits<double>::infinity(), t1 = -t0;
  auto slab = [&](double from, double along, double half) {
    if (std::abs(along) < 1e-15) {
      if (std::abs(from) >= half) t1 = t0 - 1.0;
      return;
    }
    double a = (-half - from) / along, b = (half - from) / along;
    t0 = std::max(t0, std::min(a, b));
    t1 = std::min(t1, std::max(a, b));
  };
  // The roots of |o + t·d|² = r² over the axes in `mask`.
  auto quadric = [&](glm::dvec3 mask, double radius) {
    glm::dvec3 om = o * mask, dm = d * mask;
    double a = glm::dot(dm, dm), b = glm::dot(om, dm), c = glm::dot(om, om) - radius * radius;
    double disc = b * b - a * c;
    if (a < 1e-15 || disc <= 0.0) {
      if (c >= 0.0) t1 = t0 - 1.0;
      return;
    }
    double root = std::sqrt(disc);
    t0 = std::max(t0, (-b - root) / a);
    t1 = std::min(t1, (-b + root) / a);
  };
  switch (shape.kind) {
    case ClipShape::Kind::box:
      for (int k = 0; k < 3; ++k) slab(o[k], d[k], 0.5 * shape.size[k]);
      break;
    case ClipShape::Kind::sphere:
      quadric(glm::dvec3(1.0), shape.radius);
      break;
    case ClipShape::Kind::cylinder:  // VRML97: the axis is y
      slab(o.y, d.y, 0.5 * shape.height);
      quadric(glm::dvec3(1.0, 0.0, 1.0), shape.radius);
      break;
    default:
      ADD_FAILURE() << "AnalyticScene clips by boxes, spheres and cylinders only";
      return std::nullopt;
  }
  if (t0 >= t1) return std::nullopt;
  return std::pair{t0, t1};
}

/// Volumes, quads and clip regions whose image has a closed form at every pixel; list() is
/// what the methods render, and image() the exact answer.
struct AnalyticScene {
  Camera camera;
  std::vector<AnalyticBox> boxes;
  std::vector<AnalyticQuad> quads;
  std::vector<ClipRegion> clipRegions;
  /// The voxel spacing of the boxes' volumes, so of the methods' steps: the slicing
  /// methods' slabs are that thick, and a surface inside a slab is off by up to half a slab
  /// of volume (up to 2.7/255 at this spacing in these scenes).
  float voxel = 0.1f;

  /// The scene as the methods take it: each box a constant uint8 volume.
  RenderList list() const {
    RenderList out;
    out.camera = camera;
    out.clipRegions = clipRegions;
    uint64_t id = 1;
    for (const AnalyticBox& box : boxes) {
      glm::ivec3 dims = glm::max(glm::ivec3(glm::round((box.hi - box.lo) / voxel)), 1);
      VolumeInstance v = constantBox(box.lo, box.hi, box.color, box.alpha, box.unit, dims);
      v.id = id++;
      v.clipRegions = box.clipRegions;
      if (box.transparency) {
        v.material.emplace();
        v.material->transparency = *box.transparency;
      }
      out.volumes.push_back(std::move(v));
    }
    for (const AnalyticQuad& q : quads) {
      auto mesh = std::make_shared<Mesh>();
      mesh->positions = {q.corner, q.corner + q.u, q.corner + q.u + q.v, q.corner + q.v};
      mesh->colors.assign(4, q.color);
      mesh->indices = {0, 1, 2, 0, 2, 3};
      mesh->solid = false;
      SurfaceBatch batch;
      batch.id = id++;
      batch.mesh = mesh;
      batch.material.lit = false;
      batch.clipRegions = q.clipRegions;
      out.surfaces.push_back(std::move(batch));
    }
    return out;
  }

  /// True when every region in `regions` keeps the world point p.
  bool kept(const std::vector<uint32_t>& regions, glm::dvec3 p) const {
    for (uint32_t r : regions) {
      const ClipRegion& region = clipRegions[r];
      bool inside = false;
      for (const ClipShape& shape : region.shapes) {
        // A zero-length ray at p is inside exactly when its interval holds t = 0.
        auto span = shapeInterval(shape, p, glm::dvec3(0.0, 0.0, 1.0));
        inside = inside || (span && span->first < 0.0 && span->second > 0.0);
      }
      if (inside != (region.mode == ClipRegion::Mode::inside)) return false;
    }
    return true;
  }

  /// The colour the rule gives the ray from `origin` along unit `direction` between tNear
  /// and tFar, over a black background: each interval between consecutive events (box
  /// faces, clip crossings, quads) integrated over its exact length.
  glm::dvec3 trace(glm::dvec3 origin, glm::dvec3 direction, double tNear, double tFar) const {
    std::vector<double> events{tNear, tFar};
    ClipShape boxShape;
    for (const AnalyticBox& box : boxes) {
      boxShape.size = box.hi - box.lo;
      boxShape.worldToShape = glm::translate(glm::mat4(1.0f), -0.5f * (box.lo + box.hi));
      if (auto span = shapeInterval(boxShape, origin, direction))
        events.insert(events.end(), {span->first, span->second});
    }
    for (const ClipRegion& region : clipRegions)
      for (const ClipShape& shape : region.shapes)
        if (auto span = shapeInterval(shape, origin, direction))
          events.insert(events.end(), {span->first, span->second});
    std::vector<std::pair<double, const AnalyticQuad*>> hits;
    for (const AnalyticQuad& q : quads)
      if (auto t = q.hit(origin, direction);
          t && *t > tNear && *t < tFar && kept(q.clipRegions, origin + *t * direction))
        hits.emplace_back(*t, &q);
    for (auto& [t, q] : hits) events.push_back(t);
    std::sort(events.begin(), events.end());
    std::sort(hits.begin(), hits.end());

    glm::dvec3 color(0.0);
    double transmittance = 1.0;
    size_t nextHit = 0;
    for (size_t i = 0; i + 1 < events.size(); ++i) {
      double a = std::max(events[i], tNear), b = std::min(events[i + 1], tFar);
      for (; nextHit < hits.size() && hits[nextHit].first <= a; ++nextHit) {
        glm::dvec4 c(hits[nextHit].second->color);
        color += transmittance * c.a * glm::dvec3(c);
        transmittance *= 1.0 - c.a;
      }
      if (transmittance <= 0.0) break;
      if (b <= a) continue;
      glm::dvec3 mid = origin + 0.5 * (a + b) * direction, emission(0.0);
      double sigma = 0.0;
      for (const AnalyticBox& box : boxes)
        if (box.contains(mid) && kept(box.clipRegions, mid)) {
          sigma += box.sigma();
          emission += box.sigma() * glm::dvec3(box.color);
        }
      if (sigma <= 0.0) continue;
      double through = std::exp(-sigma * (b - a));
      color += transmittance * emission / sigma * (1.0 - through);
      transmittance *= through;
    }
    return color;
  }

  /// The exact image: each pixel's ray through its centre, between the near and far planes.
  RgbaImage image(int width, int height) const {
    RgbaImage out(width, height);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        PixelRay ray = pixelRay(camera, width, height, x, y);
        out.at(x, y) = glm::vec4(
            glm::vec3(trace(ray.ray.origin, ray.ray.direction, ray.tNear, ray.tFar)), 1.0f);
      }
    return out;
  }
};

/// Checks every pixel of `image` against the scene's closed form, each channel within
/// `tolerance`, and names the worst pixel. With `resampled` (a method that resamples an
/// intermediate image, shear-warp) the image's edge pixels are left out: those on its border
/// and those where the volumes' own image (the scene without its quads) changes by more than
/// the tolerance to a neighbour, at a box or clip edge; the quads' edges are checked.
inline void expectClosedForm(const RgbaImage& image, const AnalyticScene& scene, float tolerance,
                             bool resampled = false) {
  RgbaImage exact = scene.image(image.width, image.height);
  AnalyticScene volumes = scene;
  volumes.quads.clear();
  RgbaImage volumeImage = resampled ? volumes.image(image.width, image.height) : RgbaImage();
  auto difference = [](glm::vec4 a, glm::vec4 b) {
    glm::vec3 d = glm::abs(glm::vec3(a) - glm::vec3(b));
    return std::max({d.r, d.g, d.b});
  };
  auto edge = [&](int x, int y) {
    if (!resampled) return false;
    if (x == 0 || y == 0 || x == image.width - 1 || y == image.height - 1) return true;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (difference(volumeImage.at(x, y), volumeImage.at(x + dx, y + dy)) > tolerance)
          return true;
    return false;
  };
  float worst = 0.0f;
  int worstX = 0, worstY = 0, over = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      if (edge(x, y)) continue;
      float e = difference(image.at(x, y), exact.at(x, y));
      over += e > tolerance;
      if (e > worst) {
        worst = e;
        worstX = x;
        worstY = y;
      }
    }
  glm::vec3 got(image.at(worstX, worstY)), want(exact.at(worstX, worstY));
  EXPECT_LE(worst * 255.0f, tolerance * 255.0f)
      << over << " pixels over; worst at (" << worstX << ", " << worstY << "): got " << got.r << " "
      << got.g << " " << got.b << ", exact " << want.r << " " << want.g << " " << want.b;
  std::printf("  worst %.2f/255 at (%d, %d), %d pixels over %.1f/255\n",
              static_cast<double>(worst * 255.0f), worstX, worstY, over,
              static_cast<double>(tolerance * 255.0f));
}

}  // namespace volscene
