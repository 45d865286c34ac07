#include "samfov/operator_web/input_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace samfov::teleop {
namespace {

bool fail(std::string* error, std::string reason) {
  if (error) *error = std::move(reason);
  return false;
}

template <std::size_t N>
int indexOf(const std::array<const char*, N>& names, const std::string& key) {
  for (std::size_t i = 0; i < N; ++i) {
    if (key == names[i]) return static_cast<int>(i);
  }
  return -1;
}

// The key's JSON text for an error line, cut short: the reason must stay one short line
// whatever the client sent.
std::string quoted(const std::string& key) {
  std::string k = nlohmann::json(key).dump(-1, ' ', true, nlohmann::json::error_handler_t::replace);
  if (k.size() > 40) k = k.substr(0, 37) + "...";
  return k;
}

}  // namespace

bool parseInputJson(std::string_view body, OperatorInput* out, std::string* error) {
  const nlohmann::json j = nlohmann::json::parse(body.begin(), body.end(), nullptr, false);
  if (j.is_discarded()) return fail(error, "body is not JSON");
  if (!j.is_object()) return fail(error, "body must be a JSON object");
  OperatorInput input;
  for (const auto& [key, value] : j.items()) {
    if (key == "axes") {
      if (!value.is_object()) return fail(error, "\"axes\" must be an object");
      for (const auto& [name, v] : value.items()) {
        const int i = indexOf(kAxisNames, name);
        if (i < 0) return fail(error, "unknown axis " + quoted(name));
        if (!v.is_number()) return fail(error, "axis \"" + name + "\" must be a number");
        const double x = v.get<double>();
        const bool trigger = i == kTriggerLeft || i == kTriggerRight;
        const double lo = trigger ? 0.0 : -1.0;
        if (!std::isfinite(x) || x < lo || x > 1.0) {
          return fail(error,
                      "axis \"" + name + "\" must be in [" + (trigger ? "0" : "-1") + ", 1]");
        }
        input.axes[i] = x;
      }
    } else if (key == "buttons") {
      if (!value.is_object()) return fail(error, "\"buttons\" must be an object");
      for (const auto& [name, v] : value.items()) {
        const int i = indexOf(kButtonNames, name);
        if (i < 0) return fail(error, "unknown button " + quoted(name));
        if (!v.is_boolean()) return fail(error, "button \"" + name + "\" must be true or false");
        input.buttons[i] = v.get<bool>();
      }
    } else {
      return fail(error, "unknown key " + quoted(key) + " (expected \"axes\", \"buttons\")");
    }
  }
  *out = input;
  return true;
}

}  // namespace samfov::teleop
