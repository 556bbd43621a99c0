// fpm_drake/fpm/wheel_step.py: eq. (23) with saturation, and the seized-wheel
// check (with kinematics.motor_response and kinematics.saturate_twist).
#include <cmath>
#include <vector>

#include "constants.hpp"
#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

void wheel_speeds(const double* jacobian, size_t n, const double* twist, double* speeds) {
  for (size_t i = 0; i < n; ++i) {
    const double* row = jacobian + 3 * i;
    // BLAS adds the row's sum to a zeroed output: -0 becomes +0.
    speeds[i] = 0.0 + std::fma(row[2], twist[2], std::fma(row[0], twist[0], row[1] * twist[1]));
  }
}

namespace {

// kinematics.motor_response for one wheel, with ``gain`` = 1 − e^{−dt/τ}.
double motor_response(double speed, double command, double max_speed, bool lags, double gain) {
  const double target = np_minimum(np_maximum(command, -max_speed), max_speed);
  return lags ? speed + gain * (target - speed) : target;
}

}  // namespace

WheelStepResult wheel_step(const WheelStepInputs& in, double* twist, double* speeds,
                           double* suspects) {
  const size_t n = in.wheels;
  WheelStepResult r{1.0, in.failed_wheel, in.response, true};
  bool any_suspect = false;
  double least_measured = std::fabs(in.measured[0]);  // np.abs(measured).min()
  for (size_t i = 0; i < n; ++i) {
    suspects[i] = in.suspect_counts[i];
    if (suspects[i] != 0.0) any_suspect = true;  // NaN is true too
    const double m = std::fabs(in.measured[i]);
    if (std::isnan(least_measured)) continue;
    if (std::isnan(m) || m < least_measured) least_measured = m;
  }
  if (r.failed_wheel == 0 && in.now > in.control_period &&
      (any_suspect || least_measured < kSeizedSpeed)) {
    const double tau = in.motor_time_constant;
    const bool lags = !(tau <= 0.0);
    const double gain = lags ? 1.0 - std::exp(-in.control_period / tau) : 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double last = motor_response(in.last_measured[i], in.last_command[i],
                                         in.max_wheel_speed, lags, gain);
      const double before = motor_response(in.last_measured[i], in.command_before_last[i],
                                           in.max_wheel_speed, lags, gain);
      const double m = std::fabs(in.measured[i]);
      const bool seized =
          m < kSeizedSpeed && np_minimum(std::fabs(last), std::fabs(before)) > kSeizedTurning;
      if (seized)
        suspects[i] = suspects[i] + 1.0;
      else if (m >= kSeizedSpeed)
        suspects[i] = 0.0;
    }
    if (np_max(suspects, n) >= 2.0) {
      r.failed_wheel = np_argmax(suspects, static_cast<long>(n)) + 1;
      r.response = kStopped;
    }
  }
  if (r.response != kStopped) {
    for (size_t a = 0; a < 3; ++a) twist[a] = in.twist[a];
  } else {
    if (in.roller_move) {
      r.valid = false;  // the roller's dot product is numpy's: the reference judges it
      return r;
    }
    for (size_t a = 0; a < 3; ++a) twist[a] = 0.0;
  }
  wheel_speeds(in.jacobian, n, twist, speeds);
  // saturation_scale over the wheels that drive (not a failed one).
  double peak = 0.0;
  bool first = true;
  for (size_t i = 0; i < n; ++i) {
    if (r.failed_wheel != 0 && static_cast<long>(i) == r.failed_wheel - 1) continue;
    const double s = std::fabs(speeds[i]);
    if (first) {
      peak = s;
      first = false;
    } else if (std::isnan(s) || s > peak) {
      if (!std::isnan(peak)) peak = s;
    }
  }
  if (first) {  // no wheel drives: the reference's max of nothing raises
    r.valid = false;
    return r;
  }
  r.scale = np_maximum(peak / in.max_wheel_speed, 1.0);
  for (size_t a = 0; a < 3; ++a) twist[a] = twist[a] / r.scale;
  for (size_t i = 0; i < n; ++i) speeds[i] = speeds[i] / r.scale;
  return r;
}

}  // namespace fpm
