#pragma once
/// @file
/// Momentum-based disturbance observer (see ObserverGains in controller_gains.hpp). Real-time:
/// fixed-size, allocation-free, noexcept.

#include <array>

#include "samfov/control/controller_gains.hpp"
#include "samfov/core/types.hpp"

namespace samfov {

class MomentumObserver {
 public:
  static constexpr int kMaxDelay = 16;

  /// Non-real-time. observe_base = false leaves row 0 at zero (velocity-driven base: its torque
  /// is the inner loop's, unknown to the controller).
  void configure(const ObserverGains& gains, double period_s, bool observe_base);
  /// Restarts the estimate at zero with p_0 = M qd (and no command history).
  void reset() noexcept;

  /// One period: the momentum p = M qd at the measured state, paired with the torque commanded
  /// delay_periods ago. Returns the bounded estimate (zero when disabled). With `freeze` the
  /// estimate holds its last value; on release the observer restarts from it.
  const VectorN& update(const MatrixN& M, const MatrixN& C, const VectorN& g, const VectorN& qd,
                        bool freeze) noexcept;
  /// Records the torque commanded this period (after update()).
  void recordCommand(const VectorN& tau) noexcept;

  const VectorN& estimate() const { return output_; }
  /// The unbounded estimate r.
  const VectorN& residual() const { return residual_; }
  bool enabled() const { return gains_.enabled; }

 private:
  ObserverGains gains_;
  double period_s_ = 1e-3;
  bool observe_base_ = true;
  bool initialized_ = false;
  bool frozen_ = false;
  std::array<VectorN, kMaxDelay + 1> history_{};
  int head_ = 0;                        // slot of the latest recorded command
  long recorded_ = 0;                   // commands recorded since reset()
  VectorN integral_ = VectorN::Zero();  // p_0 + int(...) dt
  VectorN residual_ = VectorN::Zero();
  VectorN output_ = VectorN::Zero();
};

}  // namespace samfov
