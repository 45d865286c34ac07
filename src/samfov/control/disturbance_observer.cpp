#include "samfov/control/disturbance_observer.hpp"

#include <algorithm>

namespace samfov {

void MomentumObserver::configure(const ObserverGains& gains, double period_s, bool observe_base) {
  gains_ = gains;
  gains_.delay_periods = std::clamp(gains_.delay_periods, 0, kMaxDelay);
  period_s_ = period_s;
  observe_base_ = observe_base;
  reset();
}

void MomentumObserver::reset() noexcept {
  initialized_ = false;
  frozen_ = false;
  recorded_ = 0;
  head_ = 0;
  for (VectorN& tau : history_) tau.setZero();
  integral_.setZero();
  residual_.setZero();
  output_.setZero();
}

const VectorN& MomentumObserver::update(const MatrixN& M, const MatrixN& C, const VectorN& g,
                                        const VectorN& qd, bool freeze) noexcept {
  if (!gains_.enabled) {
    output_.setZero();
    return output_;
  }
  const VectorN p = M * qd;
  if (!initialized_ || recorded_ == 0) {
    // p_0: the estimate starts at zero.
    integral_ = p;
    residual_.setZero();
    initialized_ = true;
  } else if (freeze) {
    frozen_ = true;
    return output_;
  } else {
    if (frozen_) {
      // Restart from the frozen estimate: r = K_I (p - integral) = output_.
      integral_ = p - output_ / gains_.gain;
      residual_ = output_;
      frozen_ = false;
    }
    // The torque that acted in the measured period (the history holds at least one command).
    const long back = std::min<long>(gains_.delay_periods, recorded_ - 1);
    const int slot = static_cast<int>((head_ - back + 2 * (kMaxDelay + 1)) % (kMaxDelay + 1));
    const VectorN& tau = history_[static_cast<std::size_t>(slot)];
    integral_.noalias() += period_s_ * (tau + C.transpose() * qd - g + residual_);
    residual_ = gains_.gain * (p - integral_);
    if (!observe_base_) residual_[0] = 0.0;
  }
  if (!residual_.allFinite()) {
    reset();
    return output_;
  }
  output_ = residual_.cwiseMax(-gains_.limit_Nm).cwiseMin(gains_.limit_Nm);
  return output_;
}

void MomentumObserver::recordCommand(const VectorN& tau) noexcept {
  if (!gains_.enabled) return;
  head_ = (head_ + 1) % (kMaxDelay + 1);
  history_[static_cast<std::size_t>(head_)] = tau;
  ++recorded_;
}

}  // namespace samfov
