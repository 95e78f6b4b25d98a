#include "runtime/interpolate.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>

namespace volscene {

std::optional<KeySpan> findKeySpan(const std::vector<float>& key, size_t count, float fraction) {
  count = std::min(count, key.size());
  if (count == 0) return std::nullopt;
  auto end = key.begin() + static_cast<std::ptrdiff_t>(count);
  if (!(fraction > key.front())) return KeySpan{0, 0.0f};
  if (fraction >= key[count - 1]) return KeySpan{count - 1, 0.0f};
  // key[i] <= fraction < key[i + 1], so the span has positive width.
  const size_t next =
      static_cast<size_t>(std::upper_bound(key.begin(), end, fraction) - key.begin());
  const size_t i = next - 1;
  return KeySpan{i, (fraction - key[i]) / (key[next] - key[i])};
}

size_t sequencerIndex(const std::vector<float>& key, size_t count, float fraction) {
  count = std::min(count, key.size());
  auto end = key.begin() + static_cast<std::ptrdiff_t>(count);
  const size_t next =
      static_cast<size_t>(std::upper_bound(key.begin(), end, fraction) - key.begin());
  return next == 0 ? 0 : next - 1;
}

glm::quat toQuat(const Rotation& r) {
  const float length = glm::length(r.axis);
  if (!(length > 0.0f)) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  return glm::angleAxis(r.angle, r.axis / length);
}

Rotation toRotation(const glm::quat& q) {
  glm::quat p = q.w < 0.0f ? -q : q;
  const float s = std::sqrt(std::max(0.0f, 1.0f - p.w * p.w));
  Rotation r;
  r.angle = 2.0f * std::acos(std::clamp(p.w, -1.0f, 1.0f));
  if (s > 1e-7f) r.axis = glm::vec3(p.x, p.y, p.z) / s;
  return r;
}

Rotation slerpRotation(const Rotation& a, const Rotation& b, float weight) {
  glm::quat qa = toQuat(a);
  glm::quat qb = toQuat(b);
  if (glm::dot(qa, qb) < 0.0f) qb = -qb;  // the shorter arc
  glm::quat q = glm::normalize(glm::slerp(qa, qb, weight));
  if (q.w < 0.0f) q = -q;
  const float s = std::sqrt(std::max(0.0f, 1.0f - q.w * q.w));
  Rotation out;
  out.angle = 2.0f * std::acos(std::clamp(q.w, -1.0f, 1.0f));
  // No turn: keep the first key's axis rather than inventing one.
  out.axis = s > 1e-7f ? glm::vec3(q.x, q.y, q.z) / s : a.axis;
  return out;
}

glm::vec3 slerpDirection(glm::vec3 a, glm::vec3 b, float weight) {
  const float la = glm::length(a);
  const float lb = glm::length(b);
  if (!(la > 0.0f) || !(lb > 0.0f)) return la > 0.0f ? a / la : (lb > 0.0f ? b / lb : a);
  a /= la;
  b /= lb;
  const float cosine = std::clamp(glm::dot(a, b), -1.0f, 1.0f);
  const float angle = std::acos(cosine);
  const float sine = std::sin(angle);
  // Nearly equal or opposite directions have no well-defined circle: blend linearly.
  if (sine < 1e-5f) {
    glm::vec3 mixed = glm::mix(a, b, weight);
    const float length = glm::length(mixed);
    return length > 0.0f ? mixed / length : a;
  }
  return glm::normalize((std::sin((1.0f - weight) * angle) * a + std::sin(weight * angle) * b) /
                        sine);
}

}  // namespace volscene
