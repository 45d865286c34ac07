// POST /api/input bodies (the operator page's JSON) -> teleop::parseInputJson. Beyond crashes,
// the parser's contract is checked: an accepted input is in range, a rejected one leaves the
// output untouched and has a short one-line reason.
#include <cmath>
#include <cstdlib>

#include "fuzz_util.hpp"
#include "samfov/operator_web/input_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace samfov::teleop;
  return samfov::fuzz::guarded([&] {
    const std::string body = samfov::fuzz::asString(data, size);
    OperatorInput input;
    input.axes[kLeftX] = 0.125;  // a sentinel: a rejection must not touch the output
    std::string error;
    if (parseInputJson(body, &input, &error)) {
      for (int i = 0; i < kAxisCount; ++i) {
        const double lo = (i == kTriggerLeft || i == kTriggerRight) ? 0.0 : -1.0;
        if (!std::isfinite(input.axes[i]) || input.axes[i] < lo || input.axes[i] > 1.0) {
          std::abort();
        }
      }
    } else {
      if (input.axes[kLeftX] != 0.125 || error.empty() || error.size() > 200 ||
          error.find('\n') != std::string::npos) {
        std::abort();
      }
      throw samfov::Error("input_json", error);  // the documented rejection (400)
    }
  });
}
