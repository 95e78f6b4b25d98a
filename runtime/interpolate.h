#pragma once

// The arithmetic of the interpolator and sequencer nodes (VRML97 §4.6.8, X3D 19 and 30),
// as free functions on plain values so that tests can check them against hand-worked
// answers without a world.

#include <cstddef>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <optional>
#include <vector>

#include "nodes/field.h"

namespace volscene {

/// SFRotation as a unit quaternion (the identity for a zero axis).
glm::quat toQuat(const Rotation& rotation);
/// A unit quaternion as SFRotation, angle in [0, π] about a unit axis.
Rotation toRotation(const glm::quat& q);

/// Where a fraction falls among ascending keys: the value is keyValue[index] blended
/// towards keyValue[index + 1] by weight (0 at and outside the ends).
struct KeySpan {
  size_t index = 0;
  float weight = 0.0f;
};

/// The span of `fraction` among the first `count` keys; none when count is 0. Below the
/// first key the first value holds, above the last the last; at a repeated key the later
/// value wins (the jump of a discontinuity happens at the key).
std::optional<KeySpan> findKeySpan(const std::vector<float>& key, size_t count, float fraction);

/// The index a sequencer shows for `fraction`: the last key at or below it (0 below all).
size_t sequencerIndex(const std::vector<float>& key, size_t count, float fraction);

/// Spherical interpolation from `a` to `b` along the shorter of the two arcs between
/// them, as browsers do; the result's angle lies in [0, pi].
Rotation slerpRotation(const Rotation& a, const Rotation& b, float weight);

/// Interpolation of directions on the unit sphere along the great circle (the
/// NormalInterpolator); the result is a unit vector.
glm::vec3 slerpDirection(glm::vec3 a, glm::vec3 b, float weight);

}  // namespace volscene
