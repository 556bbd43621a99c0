// fpm_drake/fpm/kinematics.py: tracking_force, the base's velocity-tracking
// force law (OmniBaseDrive), operation for operation.
#include <cmath>

#include "kernels.hpp"

namespace fpm {

void tracking_force(const TrackingLawView& law, const double* x, const double* motors,
                    double (*hypot)(double, double), double* generalized) {
  double twist[3];
  for (size_t r = 0; r < 3; ++r) {
    double total = 0.0;
    for (size_t i = 0; i < law.wheels; ++i) total += law.forward[r * law.wheels + i] * motors[i];
    twist[r] = total;
  }
  const double v_x = twist[0], v_y = twist[1], omega = twist[2];
  const double theta = x[law.theta_index];
  const double c = std::cos(theta), s = std::sin(theta);
  const double desired_x = c * v_x - s * v_y, desired_y = s * v_x + c * v_y;
  const size_t k = law.velocity_index;
  const double tau = law.time_constant, limit = law.max_force;
  double f_x = law.mass * ((desired_x - x[k]) / tau - omega * desired_y);
  double f_y = law.mass * ((desired_y - x[k + 1]) / tau + omega * desired_x);
  const double norm = hypot(f_x, f_y);
  if (norm > limit) {
    f_x = f_x * limit / norm;
    f_y = f_y * limit / norm;
  }
  // Python's min(max(v, -T), T): max keeps v unless -T > v, min unless T < it.
  double torque = law.inertia / tau * (omega - x[k + 2]);
  if (-law.max_torque > torque) torque = -law.max_torque;
  if (law.max_torque < torque) torque = law.max_torque;
  for (size_t i = 0; i < law.num_velocities; ++i) generalized[i] = 0.0;
  generalized[law.force_index] = f_x;
  generalized[law.force_index + 1] = f_y;
  generalized[law.force_index + 2] = torque;
  for (size_t i = 0; i < law.wheels; ++i)
    generalized[law.wheel_velocity[i]] =
        law.wheel_gain * (motors[i] / law.wheel_radius - x[law.wheel_state[i]]);
}

}  // namespace fpm
