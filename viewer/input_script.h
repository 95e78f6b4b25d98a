#pragma once
// The viewer's input as text, one timestamped event a line, so that a session can be
// recorded (`--record`) and played back headless (`--replay`):
//
//   # comment
//   0.00 move 320 200        pointer at window pixel (x right, y down)
//   0.10 press left          button down: left, middle or right
//   0.50 release left
//   0.60 wheel 1.5           wheel clicks, positive away from the user
//   0.70 keydown Up          a key by name (see keyNames in input_script.cpp)
//   1.00 keyup Up
//   1.10 select Cutter       inspector: select the node DEF'd so
//   1.20 set Cutter translation 0.3 0 0   inspector: send a field value
//   2.00 screenshot out.png  write the window to a file
//   2.10 close               close the window
//
// Times are seconds from the start and never decrease.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nodes/field.h"

namespace volscene {

/// One input event of the viewer.
struct InputEvent {
  enum class Kind : uint8_t {
    move,
    press,
    release,
    wheel,
    keydown,
    keyup,
    select,
    set,
    screenshot,
    close
  };
  double time = 0.0;
  Kind kind = Kind::move;
  /// move: the pointer's pixel; wheel: clicks in x.
  float x = 0.0f, y = 0.0f;
  /// press/release: "left", "middle", "right"; keydown/keyup: the key's name; select and
  /// set: the DEF name; screenshot: the file.
  std::string name;
  /// set: the field and its value as text.
  std::string field, value;
  bool operator==(const InputEvent&) const = default;
};

/// The events of a script, or the first error with its line number.
struct InputScript {
  std::vector<InputEvent> events;
  std::string error;
};

/// Parses a script (see the top of this header).
InputScript parseInputScript(std::string_view text);
/// Reads and parses a script file.
InputScript readInputScript(const std::string& path);
/// One event as a script line (no newline); parseInputScript reads it back.
std::string formatInputEvent(const InputEvent& event);

/// A field value as text: numbers separated by spaces (MFFloat, MFVec3f and MFColor list
/// every component in a row), TRUE/FALSE, a string as is. Empty for the types the viewer
/// does not edit (nodes, images, matrices, the other MF types).
std::optional<std::string> fieldValueText(const FieldValue& value, FieldType type);
/// Reads text as fieldValueText writes it into a value of `type`; nullopt when the text
/// is not one (wrong count of numbers, not a number, a type the viewer does not edit).
std::optional<FieldValue> parseFieldValueText(std::string_view text, FieldType type);

}  // namespace volscene
