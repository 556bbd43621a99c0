// fpm_drake/fpm/rotational.py: eqs. (16)–(20).
#include <cmath>

#include "constants.hpp"
#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

// half_turn: values(ψ + π) on the grid (a roll for even N, np.interp for odd N).
void half_turn(const double* values, size_t n, double* out) {
  if (n % 2 == 0) {
    const size_t half = n / 2;
    for (size_t i = 0; i < half; ++i) out[i] = values[i + half];
    for (size_t i = half; i < n; ++i) out[i] = values[i - half];
    return;
  }
  // np.interp((arange(n) + n/2) % n, arange(n + 1), append(values, values[0])):
  // the positions are half-integers, so x_j < x < x_{j+1} with j = floor(x).
  const double half = static_cast<double>(n) / 2.0;
  for (size_t i = 0; i < n; ++i) {
    const double x = py_mod(static_cast<double>(i) + half, static_cast<double>(n));
    const size_t j = static_cast<size_t>(std::floor(x));
    const double y0 = values[j], y1 = values[j + 1 == n ? 0 : j + 1];
    const double x0 = static_cast<double>(j), x1 = static_cast<double>(j + 1);
    const double slope = (y1 - y0) / (x1 - x0);
    double r = slope * (x - x0) + y0;
    if (std::isnan(r)) {
      r = slope * (x - x1) + y1;
      if (std::isnan(r) && y0 == y1) r = y0;
    }
    out[i] = r;
  }
}

// desired_heading
double desired_heading(double g_x, double g_y, double distance, double goal_heading,
                       double goal_heading_radius) {
  const double bearing = std::atan2(g_y, g_x);
  const double weight =
      py_min(1.0, py_max(0.0, (2.0 * goal_heading_radius - distance) / goal_heading_radius));
  return wrap_angle(bearing + weight * wrap_angle(goal_heading - bearing));
}

// window_integral: h(φ) of eq. (19), a cumulative sum as numpy's (sequential).
void window_integral(const double* values, size_t n, double half_width, double* h) {
  const double step = 2.0 * kPi / static_cast<double>(n);
  const double rounded = py_round(half_width / step);
  const long limit = static_cast<long>((n - 1) / 2);
  const long w = rounded < static_cast<double>(limit) ? static_cast<long>(rounded) : limit;
  if (w == 0) {
    for (size_t i = 0; i < n; ++i) h[i] = values[i] * step;
    return;
  }
  // padded = [0, values[-w:], values, values[:w]]; cumulative = cumsum(padded)
  const size_t width = static_cast<size_t>(w);
  const Buffer cumulative = buffer(n + 2 * width + 1);
  double sum = 0.0;
  size_t at = 0;
  cumulative[at++] = sum;  // the padded 0
  for (size_t i = n - width; i < n; ++i) cumulative[at++] = (sum += values[i]);
  for (size_t i = 0; i < n; ++i) cumulative[at++] = (sum += values[i]);
  for (size_t i = 0; i < width; ++i) cumulative[at++] = (sum += values[i]);
  for (size_t i = 0; i < n; ++i) h[i] = (cumulative[i + 2 * width + 1] - cumulative[i]) * step;
}

// descend
long descend(const double* values, long n, long index) {
  for (long step = 0; step < n; ++step) {
    const long left = wrap_index(index, -1, n);
    const long right = wrap_index(index, 1, n);
    const long lower = values[left] < values[right] ? left : right;
    if (values[lower] >= values[index]) return index;
    index = lower;
  }
  return index;
}

// choose_orientation_index: φ_ori = argmin h (eq. 19) with its tie-break and
// hysteresis; previous_target NaN for None.
long choose_orientation_index(const double* directions, const double* h, long n,
                              double previous_target, double hysteresis) {
  long best = np_argmin(h, n);
  const double h_min = h[best];
  const double threshold = h_min + 1e-12 * py_max(1.0, std::fabs(h_min));
  long tied = 0;
  for (long i = 0; i < n; ++i)
    if (h[i] <= threshold) ++tied;
  if (tied > 1) {
    // tied[argmin(|directions[tied]|)]
    long winner = -1;
    double closest = 0.0;
    for (long i = 0; i < n; ++i) {
      if (!(h[i] <= threshold)) continue;
      const double off = std::fabs(directions[i]);
      if (winner < 0 || off < closest) {
        winner = i;
        closest = off;
      }
    }
    best = winner;
  }
  if (std::isnan(previous_target) || !std::isfinite(previous_target) || hysteresis <= 0.0)
    return best;
  const long kept = descend(h, n, grid_index(previous_target, n));
  const double h_max = np_max(h, static_cast<size_t>(n));
  if (h[kept] <= h_min + hysteresis * (h_max - h_min)) return kept;
  return best;
}

// refine_minimum
double refine_minimum(const double* directions, const double* h, long n, long index) {
  const double h_left = h[wrap_index(index, -1, n)];
  const double h_mid = h[index];
  const double h_right = h[wrap_index(index, 1, n)];
  const double curvature = h_left - 2.0 * h_mid + h_right;
  double offset = 0.0;
  if (curvature > 0.0) offset = py_min(0.5, py_max(-0.5, 0.5 * (h_left - h_right) / curvature));
  return wrap_angle(directions[index] + offset * 2.0 * kPi / static_cast<double>(n));
}

// omega_command: our completion of the truncated eq. (20).
double omega_command(double phi_ori, const RotationalParams& r, double control_period) {
  const double error = std::fabs(phi_ori);
  if (!r.enabled || error <= r.heading_deadband || error == 0.0) return 0.0;
  double speed = py_min(py_max(r.omega_gain * error, r.omega_min), r.omega_max);
  speed = py_min(speed, error / control_period);
  return std::copysign(speed, phi_ori);
}

}  // namespace

RotationalResult rotational_decision(long num_directions, Values ranges, const double* contour,
                                     double g_x, double g_y, double goal_distance,
                                     double goal_heading, double previous_target,
                                     bool has_aligned, double aligned_heading, double turning,
                                     const RotationalParams& r, double* mu_goal,
                                     double* mu_obstacle, double* mu_mix, double* h) {
  const long n = num_directions;
  const size_t size = static_cast<size_t>(n);
  const double* directions = cached_grid(n);
  RotationalResult result;
  if (goal_distance <= r.goal_snap_radius) {
    has_aligned = true;  // at the goal: its heading itself
    aligned_heading = goal_heading;
  }
  if (!has_aligned) {
    result.heading = desired_heading(g_x, g_y, goal_distance, goal_heading, r.goal_heading_radius);
    // rotational_obstacle_pmf: sanitize_ranges, then μ_o^r = clip(μ_e^r − μ_c^r,
    // 0, 1) with μ_e^r = d(ψ)/α and μ_c^r = l(ψ)/α (eqs. 16–17), front/back.
    bool all_known = true;
    for (size_t k = 0; k < size; ++k) {
      mu_obstacle[k] = np_minimum(ranges[k], r.sensing_range);  // d(ψ), capped
      all_known = all_known && mu_obstacle[k] >= 0.0;
    }
    if (!all_known)
      for (size_t k = 0; k < size; ++k)
        if (!(mu_obstacle[k] >= 0.0)) mu_obstacle[k] = kRangeUnknown;
    for (size_t k = 0; k < size; ++k)
      mu_obstacle[k] = np_clip((mu_obstacle[k] - contour[k]) / r.alpha, 0.0, 1.0);
    if (r.front_back_symmetric) {
      const Buffer turned = buffer(size);
      half_turn(mu_obstacle, size, turned.get());
      for (size_t k = 0; k < size; ++k) mu_obstacle[k] = np_minimum(mu_obstacle[k], turned[k]);
    }
  } else {
    result.heading = aligned_heading;
    for (size_t k = 0; k < size; ++k) mu_obstacle[k] = 1.0;
  }
  const double closeness = py_min(1.0, goal_distance / r.epsilon);
  // rotational_goal_pmf: eqs. (12)–(13)'s triangle upside down,
  // triangle_pmf(ψ, heading + π, 1, η·closeness)
  const double peak = 1.0, trough = r.eta * closeness;
  const double peak_direction = wrap_angle(result.heading + kPi);
  for (size_t k = 0; k < size; ++k) {
    double distance = std::fabs(directions[k] - peak_direction);
    distance = np_minimum(distance, 2.0 * kPi - distance);
    mu_goal[k] = peak - (peak - trough) * distance / kPi;
    mu_mix[k] = mu_goal[k] * mu_obstacle[k];  // eq. (18)
  }
  window_integral(mu_mix, size, r.window_half_width, h);  // eq. (19)
  result.index = choose_orientation_index(directions, h, n, previous_target, r.hysteresis);
  double phi_ori = refine_minimum(directions, h, n, result.index);
  if (phi_ori * turning < 0.0 && std::fabs(phi_ori) > kPi - 2.0 * kPi / static_cast<double>(n))
    phi_ori -= std::copysign(2.0 * kPi, phi_ori);
  result.phi_ori = phi_ori;
  result.omega = omega_command(phi_ori, r, r.control_period);
  return result;
}

}  // namespace fpm
