// A teleop input script (datasets/teleop/README.md, "Input devices") -> loadInputScript, then
// read at every row's time, between rows and past the end. An accepted script must read back
// within the documented ranges and hold each row; a violation aborts (a finding).
#include <cmath>
#include <cstdlib>
#include <limits>

#include "fuzz_util.hpp"
#include "samfov/operator_input/script_input.hpp"

namespace {

using samfov::teleop::InputReading;

void check(bool ok) {
  if (!ok) std::abort();
}

void checkRanges(const InputReading& r) {
  for (int a = 0; a < samfov::teleop::kAxisCount; ++a) {
    const double v = r.input.axes[a];
    const bool trigger = a == samfov::teleop::kTriggerLeft || a == samfov::teleop::kTriggerRight;
    check(std::isfinite(v) && v >= (trigger ? 0.0 : -1.0) && v <= 1.0);
    if (!r.connected) check(v == 0.0);
  }
  if (!r.connected) {
    for (bool b : r.input.buttons) check(!b);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const std::string path =
        samfov::fuzz::ScratchDir::write("input.csv", samfov::fuzz::asString(data, size));
    samfov::teleop::ScriptInput script = samfov::teleop::loadInputScript(path, 0.25);
    const auto& rows = script.rows();
    check(!rows.empty() && rows.front().t_s >= 0.0);
    checkRanges(script.read(-std::numeric_limits<double>::infinity()));
    check(!script.read(std::nextafter(rows.front().t_s, -1.0)).connected);
    for (std::size_t i = 0; i < rows.size() && i < 1000; ++i) {
      if (i > 0) check(rows[i].t_s > rows[i - 1].t_s);
      const InputReading r = script.read(rows[i].t_s);
      check(r.connected && r.last_event_s == rows[i].t_s);
      check(r.input.axes == rows[i].input.axes && r.input.buttons == rows[i].input.buttons);
      checkRanges(r);
      const double mid =
          i + 1 < rows.size() ? 0.5 * (rows[i].t_s + rows[i + 1].t_s) : rows[i].t_s + 0.1;
      checkRanges(script.read(mid));
    }
    for (double t : {std::nextafter(script.endTime(), std::numeric_limits<double>::infinity()),
                     std::numeric_limits<double>::infinity()}) {
      const InputReading after = script.read(t);
      check(!after.connected && after.last_event_s == rows.back().t_s);
      checkRanges(after);
    }
  });
}
