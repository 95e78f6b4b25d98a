#pragma once
// Viewer navigation as NavigationInfo asks (VRML97 §6.29): EXAMINE orbits, pans and zooms
// about a centre of rotation; WALK moves in the horizontal plane; FLY moves along the view
// direction; NONE leaves the camera alone. Pure camera arithmetic with no window or GL, so
// an input sequence gives the same camera on every machine.
#include <string>
#include <vector>

#include "nodes/node.h"
#include "runtime/events.h"
#include "runtime/render_list.h"

namespace volscene {

/// A NavigationInfo type the viewer implements.
enum class NavigationType : uint8_t { examine, walk, fly, any, none };

/// "EXAMINE", "WALK", "FLY", "ANY", "NONE".
std::string_view navigationTypeName(NavigationType type);

/// The bound NavigationInfo's fields as the viewer uses them (VRML97 defaults).
struct NavigationInfo {
  /// The listed types that are implemented, in file order; never empty.
  std::vector<NavigationType> type{NavigationType::walk, NavigationType::any};
  /// Metres per second in WALK and FLY.
  float speed = 1.0f;
  /// Collision distance, eye height, step height.
  glm::vec3 avatarSize{0.25f, 1.6f, 0.75f};
  bool headlight = true;
};

/// The fields of a NavigationInfo node (the defaults where `node` is null); unknown type
/// names are skipped, and an empty list becomes {WALK, ANY} as no list does.
NavigationInfo navigationInfoOf(const Node* node);

/// The modes the user may switch between: the listed ones, or all three moving modes
/// when the list has ANY; empty when the first listed type is NONE and ANY is absent.
std::vector<NavigationType> selectableModes(const NavigationInfo& info);

/// Mouse buttons as navigation reads them.
enum class DragButton : uint8_t { left, middle, right };

/// Keys held down during a WALK or FLY step, each 0 or 1.
struct MoveKeys {
  float forward = 0.0f, backward = 0.0f;
  float left = 0.0f, right = 0.0f;  ///< sideways steps
  float turnLeft = 0.0f, turnRight = 0.0f;
  float up = 0.0f, down = 0.0f;  ///< FLY only
  bool any() const {
    return forward + backward + left + right + turnLeft + turnRight + up + down > 0.0f;
  }
};

/// The camera a user moves. Rates: a drag across the viewport's height turns EXAMINE
/// and WALK/FLY by pi radians; a pan moves the point at the centre of rotation with the
/// pointer; a wheel click zooms the distance to the centre by 0.9 (or its inverse);
/// WALK/FLY keys move `speed` metres and turn pi/2 radians per second; a WALK drag
/// across the viewport's height moves 4 * speed metres.
class Navigator {
 public:
  /// Starts from `camera` (the bound Viewpoint's), turning about `centre`.
  void reset(const Camera& camera, glm::vec3 centre, const NavigationInfo& info);
  const Camera& camera() const { return camera_; }
  glm::vec3 centre() const { return centre_; }
  const NavigationInfo& info() const { return info_; }
  /// The mode in use: the first selectable mode (NONE when there is none).
  NavigationType mode() const { return mode_; }
  /// Switches to `mode` when it is selectable; false otherwise.
  bool setMode(NavigationType mode);
  /// Switches to the next selectable mode (in selectableModes order).
  void nextMode();
  /// A drag of `delta` pixels (x right, y down) in a viewport `viewportHeight` pixels high.
  void drag(glm::vec2 delta, DragButton button, float viewportHeight);
  /// `clicks` wheel clicks (positive: away from the user, towards the scene).
  void wheel(float clicks);
  /// `seconds` of WALK or FLY movement with `keys` held.
  void move(const MoveKeys& keys, float seconds);
  bool headlight() const { return headlight_; }
  void toggleHeadlight() { headlight_ = !headlight_; }
  /// Writes the camera and the headlight into a frame built from the bound Viewpoint;
  /// the far plane still encloses the frame's bounds from the new position.
  void apply(RenderList& list) const;

 private:
  void turn(glm::quat rotation, glm::vec3 pivot);
  glm::vec3 horizontalForward() const;
  Camera camera_;
  glm::vec3 centre_{0.0f};
  NavigationInfo info_;
  NavigationType mode_ = NavigationType::none;
  bool headlight_ = true;
};

/// The centre a Viewpoint turns about: its X3D centerOfRotation, when set (not 0 0 0),
/// placed as the viewpoint is (rigidly: `camera` is the viewpoint's world camera), else
/// `fallback`.
glm::vec3 centreOfRotation(const Node& viewpoint, const Camera& camera, glm::vec3 fallback);

/// Index `current` moved `delta` places through `count` entries, wrapping around; 0 when
/// there are none.
int cycleIndex(int current, int count, int delta);

/// The pointing ray through window position `pixel` (x right, y down; pixel centres at
/// +0.5) of a viewport `size` pixels large seen by `camera`; the button is up.
PointerInput pointerRay(const Camera& camera, glm::vec2 pixel, glm::ivec2 size);

/// A camera whose view fits `box` (a sphere around it) in a square image with field of
/// view `fieldOfView`, looking down -z from in front of it.
Camera frameBounds(const Bounds& box, float fieldOfView);

}  // namespace volscene
