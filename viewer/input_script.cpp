#include "viewer/input_script.h"

#include <charconv>
#include <fstream>
#include <sstream>

namespace volscene {
namespace {

constexpr std::pair<std::string_view, InputEvent::Kind> kindNames[] = {
    {"move", InputEvent::Kind::move},
    {"press", InputEvent::Kind::press},
    {"release", InputEvent::Kind::release},
    {"wheel", InputEvent::Kind::wheel},
    {"keydown", InputEvent::Kind::keydown},
    {"keyup", InputEvent::Kind::keyup},
    {"select", InputEvent::Kind::select},
    {"set", InputEvent::Kind::set},
    {"screenshot", InputEvent::Kind::screenshot},
    {"close", InputEvent::Kind::close},
};

template <class T>
bool parseNumber(std::string_view text, T& out) {
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), out);
  return error == std::errc() && end == text.data() + text.size() && !text.empty();
}

template <class T>
std::string numberText(T value) {
  char buffer[64];
  auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, error == std::errc() ? end : buffer);
}

std::vector<std::string_view> words(std::string_view text) {
  std::vector<std::string_view> out;
  size_t at = 0;
  while (true) {
    at = text.find_first_not_of(" \t\r", at);
    if (at == std::string_view::npos) return out;
    size_t end = text.find_first_of(" \t\r", at);
    out.push_back(text.substr(at, end == std::string_view::npos ? end : end - at));
    if (end == std::string_view::npos) return out;
    at = end;
  }
}

// The rest of a line after `count` words, with the surrounding blanks removed.
std::string_view restAfter(std::string_view line, size_t count) {
  size_t at = 0;
  for (size_t i = 0; i < count; ++i) {
    at = line.find_first_not_of(" \t", at);
    at = at == std::string_view::npos ? line.size() : line.find_first_of(" \t", at);
    if (at == std::string_view::npos) return {};
  }
  at = line.find_first_not_of(" \t", at);
  if (at == std::string_view::npos) return {};
  size_t end = line.find_last_not_of(" \t\r");
  return line.substr(at, end + 1 - at);
}

template <class T>
std::optional<std::vector<T>> numbers(std::string_view text, size_t count) {
  std::vector<std::string_view> parts = words(text);
  if (parts.size() != count) return std::nullopt;
  std::vector<T> out(count);
  for (size_t i = 0; i < count; ++i)
    if (!parseNumber(parts[i], out[i])) return std::nullopt;
  return out;
}

template <class T>
std::string join(const T* values, int count) {
  std::string out;
  for (int i = 0; i < count; ++i) out += (i ? " " : "") + numberText(values[i]);
  return out;
}

// Vector types by their component count, float or double.
template <class V>
std::optional<FieldValue> vectorOf(std::string_view text) {
  auto parsed = numbers<typename V::value_type>(text, V::length());
  if (!parsed) return std::nullopt;
  V v;
  for (int i = 0; i < V::length(); ++i) v[i] = (*parsed)[static_cast<size_t>(i)];
  return v;
}

template <class V>
std::string vectorText(const V& v) {
  return join(&v[0], V::length());
}

// MFFloat and the MF vector types: all components in a row.
template <class V>
std::optional<FieldValue> listOf(std::string_view text, int components) {
  size_t count = words(text).size();
  if (count % static_cast<size_t>(components) != 0) return std::nullopt;
  auto parsed = numbers<float>(text, count);
  if (!parsed) return std::nullopt;
  std::vector<V> out(count / static_cast<size_t>(components));
  for (size_t i = 0; i < parsed->size(); ++i)
    reinterpret_cast<float*>(out.data())[i] = (*parsed)[i];
  return out;
}

template <class V>
std::string listText(const std::vector<V>& values, int components) {
  return values.empty() ? std::string()
                        : join(reinterpret_cast<const float*>(values.data()),
                               static_cast<int>(values.size()) * components);
}

}  // namespace

InputScript parseInputScript(std::string_view text) {
  InputScript script;
  int lineNumber = 0;
  double last = 0.0;
  while (!text.empty()) {
    size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    ++lineNumber;
    std::vector<std::string_view> parts = words(line);
    if (parts.empty() || parts[0].starts_with('#')) continue;
    auto fail = [&](const std::string& why) {
      script.error = "line " + std::to_string(lineNumber) + ": " + why;
      script.events.clear();
      return script;
    };
    InputEvent event;
    if (!parseNumber(parts[0], event.time) || event.time < last)
      return fail("a time in seconds, not before the previous one, expected");
    last = event.time;
    if (parts.size() < 2) return fail("an event expected after the time");
    bool known = false;
    for (const auto& [name, kind] : kindNames)
      if (name == parts[1]) {
        event.kind = kind;
        known = true;
      }
    if (!known) return fail("unknown event \"" + std::string(parts[1]) + "\"");
    using K = InputEvent::Kind;
    switch (event.kind) {
      case K::move:
        if (parts.size() != 4 || !parseNumber(parts[2], event.x) || !parseNumber(parts[3], event.y))
          return fail("move wants X Y");
        break;
      case K::wheel:
        if (parts.size() != 3 || !parseNumber(parts[2], event.x)) return fail("wheel wants clicks");
        break;
      case K::press:
      case K::release:
        if (parts.size() != 3 ||
            (parts[2] != "left" && parts[2] != "middle" && parts[2] != "right"))
          return fail("press and release want left, middle or right");
        event.name = parts[2];
        break;
      case K::keydown:
      case K::keyup:
      case K::select:
        if (parts.size() != 3) return fail(std::string(parts[1]) + " wants one name");
        event.name = parts[2];
        break;
      case K::screenshot:
        event.name = restAfter(line, 2);
        if (event.name.empty()) return fail("screenshot wants a file");
        break;
      case K::set:
        if (parts.size() < 5) return fail("set wants DEF FIELD VALUE");
        event.name = parts[2];
        event.field = parts[3];
        event.value = restAfter(line, 4);
        break;
      case K::close:
        if (parts.size() != 2) return fail("close takes nothing");
        break;
    }
    script.events.push_back(std::move(event));
  }
  return script;
}

InputScript readInputScript(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {{}, path + ": cannot be read"};
  std::stringstream text;
  text << in.rdbuf();
  InputScript script = parseInputScript(text.str());
  if (!script.error.empty()) script.error = path + ": " + script.error;
  return script;
}

std::string formatInputEvent(const InputEvent& event) {
  std::string_view kind;
  for (const auto& [name, k] : kindNames)
    if (k == event.kind) kind = name;
  std::string line = numberText(event.time) + " " + std::string(kind);
  using K = InputEvent::Kind;
  switch (event.kind) {
    case K::move:
      return line + " " + numberText(event.x) + " " + numberText(event.y);
    case K::wheel:
      return line + " " + numberText(event.x);
    case K::set:
      return line + " " + event.name + " " + event.field + " " + event.value;
    case K::close:
      return line;
    default:
      return line + " " + event.name;
  }
}

std::optional<std::string> fieldValueText(const FieldValue& value, FieldType type) {
  if (!holdsType(value, type)) return std::nullopt;
  switch (type) {
    case FieldType::SFBool:
      return std::get<bool>(value) ? "TRUE" : "FALSE";
    case FieldType::SFInt32:
      return numberText(std::get<int32_t>(value));
    case FieldType::SFFloat:
      return numberText(std::get<float>(value));
    case FieldType::SFDouble:
    case FieldType::SFTime:
      return numberText(std::get<double>(value));
    case FieldType::SFString:
      return std::get<std::string>(value);
    case FieldType::SFVec2f:
      return vectorText(std::get<glm::vec2>(value));
    case FieldType::SFVec3f:
    case FieldType::SFColor:
      return vectorText(std::get<glm::vec3>(value));
    case FieldType::SFVec4f:
    case FieldType::SFColorRGBA:
      return vectorText(std::get<glm::vec4>(value));
    case FieldType::SFVec2d:
      return vectorText(std::get<glm::dvec2>(value));
    case FieldType::SFVec3d:
      return vectorText(std::get<glm::dvec3>(value));
    case FieldType::SFVec4d:
      return vectorText(std::get<glm::dvec4>(value));
    case FieldType::SFRotation: {
      const Rotation& r = std::get<Rotation>(value);
      return vectorText(glm::vec4(r.axis, r.angle));
    }
    case FieldType::MFFloat:
      return listText(std::get<std::vector<float>>(value), 1);
    case FieldType::MFVec3f:
    case FieldType::MFColor:
      return listText(std::get<std::vector<glm::vec3>>(value), 3);
    default:
      return std::nullopt;
  }
}

std::optional<FieldValue> parseFieldValueText(std::string_view text, FieldType type) {
  switch (type) {
    case FieldType::SFBool:
      if (text == "TRUE") return true;
      if (text == "FALSE") return false;
      return std::nullopt;
    case FieldType::SFInt32: {
      int32_t v = 0;
      return parseNumber(text, v) ? std::optional<FieldValue>(v) : std::nullopt;
    }
    case FieldType::SFFloat: {
      float v = 0;
      return parseNumber(text, v) ? std::optional<FieldValue>(v) : std::nullopt;
    }
    case FieldType::SFDouble:
    case FieldType::SFTime: {
      double v = 0;
      return parseNumber(text, v) ? std::optional<FieldValue>(v) : std::nullopt;
    }
    case FieldType::SFString:
      return std::string(text);
    case FieldType::SFVec2f:
      return vectorOf<glm::vec2>(text);
    case FieldType::SFVec3f:
    case FieldType::SFColor:
      return vectorOf<glm::vec3>(text);
    case FieldType::SFVec4f:
    case FieldType::SFColorRGBA:
      return vectorOf<glm::vec4>(text);
    case FieldType::SFVec2d:
      return vectorOf<glm::dvec2>(text);
    case FieldType::SFVec3d:
      return vectorOf<glm::dvec3>(text);
    case FieldType::SFVec4d:
      return vectorOf<glm::dvec4>(text);
    case FieldType::SFRotation: {
      auto v = vectorOf<glm::vec4>(text);
      if (!v) return std::nullopt;
      glm::vec4 r = std::get<glm::vec4>(*v);
      return Rotation{glm::vec3(r), r.w};
    }
    case FieldType::MFFloat:
      return listOf<float>(text, 1);
    case FieldType::MFVec3f:
    case FieldType::MFColor:
      return listOf<glm::vec3>(text, 3);
    default:
      return std::nullopt;
  }
}

}  // namespace volscene
