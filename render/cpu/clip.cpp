#include "render/cpu/clip.h"

#include <cmath>

namespace volscene {

namespace {

/// Appends the real roots of a·t² + b·t + c = 0 that lie in (tMin, tMax).
void addRoots(double a, double b, double c, double tMin, double tMax, std::vector<double>& ts) {
  auto add = [&](double t) {
    if (t > tMin && t < tMax) ts.push_back(t);
  };
  if (a == 0.0) {
    if (b != 0.0) add(-c / b);
    return;
  }
  double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return;
  double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  add(q / a);
  if (q != 0.0) add(c / q);
}

void addPlane(double origin, double direction, double at, double tMin, double tMax,
              std::vector<double>& ts) {
  if (direction == 0.0) return;
  double t = (at - origin) / direction;
  if (t > tMin && t < tMax) ts.push_back(t);
}

/// Fixed and skewed, so that parity rays rarely graze an axis-aligned face.
const glm::dvec3 kParityDirection = glm::normalize(glm::dvec3(0.5773, 0.6123, 0.5407));

}  // namespace

PreparedClipRegion::PreparedClipRegion(const ClipRegion& region) : mode_(region.mode) {
  for (const ClipShape& shape : region.shapes) {
    Shape s{shape, glm::dmat4(shape.worldToShape), {}};
    if (shape.kind == ClipShape::Kind::mesh && shape.mesh)
      s.bvh = TriangleBvh(bvhTrianglesOf(*shape.mesh));
    shapes_.push_back(std::move(s));
  }
}

bool PreparedClipRegion::contains(const Shape& s, const glm::dvec3& world) const {
  glm::dvec3 p = glm::dvec3(s.worldToShape * glm::dvec4(world, 1.0));
  const ClipShape& shape = s.shape;
  double r = shape.radius, h = shape.height;
  switch (shape.kind) {
    case ClipShape::Kind::box: {
      glm::dvec3 half = glm::dvec3(shape.size) * 0.5;
      return std::abs(p.x) <= half.x && std::abs(p.y) <= half.y && std::abs(p.z) <= half.z;
    }
    case ClipShape::Kind::sphere:
      return glm::dot(p, p) <= r * r;
    case ClipShape::Kind::cylinder:
      return std::abs(p.y) <= 0.5 * h && p.x * p.x + p.z * p.z <= r * r;
    case ClipShape::Kind::cone: {
      // VRML Cone: apex at y = h/2, base of radius r at y = -h/2.
      if (std::abs(p.y) > 0.5 * h || h <= 0.0) return false;
      double rho = r * (0.5 * h - p.y) / h;
      return p.x * p.x + p.z * p.z <= rho * rho;
    }
    case ClipShape::Kind::halfSpace:
      return glm::dot(glm::dvec3(shape.plane), p) + static_cast<double>(shape.plane.w) >= 0.0;
    case ClipShape::Kind::mesh: {
      // Inside a closed mesh: an odd number of crossings on a ray to infinity.
      static thread_local std::vector<BvhHit> hits;
      hits.clear();
      s.bvh.intersectAll({p, kParityDirection}, 0.0, INFINITY, hits);
      return hits.size() % 2 == 1;
    }
  }
  return false;
}

bool PreparedClipRegion::keeps(const glm::dvec3& world) const {
  bool inside = false;
  for (const Shape& s : shapes_)
    if (contains(s, world)) {
      inside = true;
      break;
    }
  return mode_ == ClipRegion::Mode::inside ? inside : !inside;
}

void PreparedClipRegion::crossings(const Ray& worldRay, double tMin, double tMax,
                                   std::vector<double>& ts) const {
  for (const Shape& s : shapes_) {
    // An affine map keeps the ray parameter: t means the same point in both frames.
    glm::dvec3 o = glm::dvec3(s.worldToShape * glm::dvec4(worldRay.origin, 1.0));
    glm::dvec3 d = glm::dvec3(s.worldToShape * glm::dvec4(worldRay.direction, 0.0));
    const ClipShape& shape = s.shape;
    double r = shape.radius, h = shape.height;
    switch (shape.kind) {
      case ClipShape::Kind::box:
        for (int axis = 0; axis < 3; ++axis)
          for (double sign : {-0.5, 0.5})
            addPlane(o[axis], d[axis], sign * shape.size[axis], tMin, tMax, ts);
        break;
      case ClipShape::Kind::sphere:
        addRoots(glm::dot(d, d), 2.0 * glm::dot(o, d), glm::dot(o, o) - r * r, tMin, tMax, ts);
        break;
      case ClipShape::Kind::cylinder:
        addRoots(d.x * d.x + d.z * d.z, 2.0 * (o.x * d.x + o.z * d.z),
                 o.x * o.x + o.z * o.z - r * r, tMin, tMax, ts);
        addPlane(o.y, d.y, -0.5 * h, tMin, tMax, ts);
        addPlane(o.y, d.y, 0.5 * h, tMin, tMax, ts);
        break;
      case ClipShape::Kind::cone: {
        if (h <= 0.0) break;
        double k2 = (r / h) * (r / h), e = 0.5 * h - o.y;
        addRoots(d.x * d.x + d.z * d.z - k2 * d.y * d.y,
                 2.0 * (o.x * d.x + o.z * d.z + k2 * e * d.y), o.x * o.x + o.z * o.z - k2 * e * e,
                 tMin, tMax, ts);
        addPlane(o.y, d.y, -0.5 * h, tMin, tMax, ts);
        addPlane(o.y, d.y, 0.5 * h, tMin, tMax, ts);
        break;
      }
      case ClipShape::Kind::halfSpace: {
        glm::dvec3 n(shape.plane);
        double dn = glm::dot(n, d);
        if (dn != 0.0) {
          double t = -(glm::dot(n, o) + static_cast<double>(shape.plane.w)) / dn;
          if (t > tMin && t < tMax) ts.push_back(t);
        }
        break;
      }
      case ClipShape::Kind::mesh: {
        static thread_local std::vector<BvhHit> hits;
        hits.clear();
        s.bvh.intersectAll({o, d}, tMin, tMax, hits);
        for (const BvhHit& hit : hits) ts.push_back(hit.t);
        break;
      }
    }
  }
}

}  // namespace volscene
