#include <algorithm>
#include <cmath>

#include "runtime/tessellate_internal.h"

namespace volscene::tess {

glm::dvec3 newellNormal(std::span<const glm::vec3> points) {
  glm::dvec3 n(0.0);
  if (points.empty()) return n;
  const glm::dvec3 origin(points[0]);
  for (size_t i = 1; i + 1 < points.size(); ++i)
    n += glm::cross(glm::dvec3(points[i]) - origin, glm::dvec3(points[i + 1]) - origin);
  return n;
}

bool triangulatePolygon(std::span<const glm::vec3> points, glm::dvec3 normal,
                        std::vector<uint32_t>& triangles) {
  const auto count = static_cast<uint32_t>(points.size());
  if (count < 3) return true;
  auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
    triangles.insert(triangles.end(), {a, b, c});
  };
  if (count == 3) {
    emit(0, 1, 2);
    return true;
  }

  // Project into the plane with a basis (u, v) such that u × v = normal, so the polygon
  // is counter-clockwise (positive area) in 2D.
  const glm::dvec3 n = glm::normalize(normal);
  const glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 u = glm::normalize(glm::cross(a, n));
  const glm::dvec3 v = glm::cross(n, u);
  // Scratch reused across calls: most faces are small and many.
  thread_local std::vector<glm::dvec2> q;
  thread_local std::vector<uint32_t> next, prev;
  q.resize(count);
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (uint32_t i = 0; i < count; ++i) {
    const glm::dvec3 p = glm::dvec3(points[i]) - glm::dvec3(points[0]);
    q[i] = {glm::dot(p, u), glm::dot(p, v)};
    lo = glm::min(lo, q[i]);
    hi = glm::max(hi, q[i]);
  }
  const glm::dvec2 extent = hi - lo;
  const double eps = 1e-12 * glm::dot(extent, extent);
  auto turn = [&](uint32_t i, uint32_t j, uint32_t k) {
    const glm::dvec2 e1 = q[j] - q[i], e2 = q[k] - q[i];
    return e1.x * e2.y - e1.y * e2.x;
  };

  bool convex = true;
  for (uint32_t i = 0; i < count && convex; ++i)
    convex = turn((i + count - 1) % count, i, (i + 1) % count) >= -eps;
  if (convex) {
    for (uint32_t i = 1; i + 1 < count; ++i) emit(0, i, i + 1);
    return true;
  }

  next.resize(count);
  prev.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    next[i] = (i + 1) % count;
    prev[i] = (i + count - 1) % count;
  }
  auto clip = [&](uint32_t i) {
    emit(prev[i], i, next[i]);
    next[prev[i]] = next[i];
    prev[next[i]] = prev[i];
  };
  // Point-in-triangle tests allowed in all; hostile polygons of huge size get fanned.
  int64_t budget = int64_t{1} << 23;
  uint32_t remaining = count, i = 0, sinceEar = 0;
  while (remaining > 3) {
    const uint32_t p = prev[i], nx = next[i];
    bool ear = turn(p, i, nx) > eps;
    for (uint32_t j = next[nx]; ear && j != p; j = next[j]) {
      --budget;
      if (q[j] == q[p] || q[j] == q[i] || q[j] == q[nx]) continue;
      ear = !(turn(p, i, j) >= 0 && turn(i, nx, j) >= 0 && turn(nx, p, j) >= 0);
    }
    if (budget < 0) {
      for (uint32_t j = next[i]; next[j] != i; j = next[j]) emit(i, j, next[j]);
      return false;
    }
    if (ear || ++sinceEar > remaining) {
      if (!ear) {
        // No ear (the polygon is not simple, or rounding): clip its most convex corner.
        uint32_t best = i;
        for (uint32_t j = next[i]; j != i; j = next[j])
          if (turn(prev[j], j, next[j]) > turn(prev[best], best, next[best])) best = j;
        i = best;
      }
      const uint32_t after = next[i];
      clip(i);
      --remaining;
      sinceEar = 0;
      i = after;
    } else {
      i = nx;
    }
  }
  emit(prev[i], i, next[i]);
  return true;
}

}  // namespace volscene::tess
