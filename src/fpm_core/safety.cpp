// fpm_drake/fpm/safety.py: the governor's clearance checks.
#include <cmath>

#include "constants.hpp"
#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

// planar_scene.valid_beams: ~isnan(r) & (r >= 0)
inline bool valid_beam(double r) { return !std::isnan(r) && r >= 0.0; }

}  // namespace

bool sector_clearance(Values ranges, const double* contour, double direction, double half_width,
                      double* clearance) {
  const long n = static_cast<long>(ranges.size);
  const long centre = grid_index(direction, n);
  const long half = neighbourhood_half(half_width, n);
  long valid = 0;
  double least = kInf;
  bool first = true;
  for (long o = -half; o <= half; ++o) {
    const size_t k = static_cast<size_t>(wrap_index(centre, o, n));
    if (!valid_beam(ranges[k])) continue;
    ++valid;
    const double value = ranges[k] - contour[k];
    least = first ? value : np_minimum(least, value);
    first = false;
  }
  if (2 * valid < 2 * half + 1) return false;
  *clearance = least;
  return true;
}

ScanReturns scan_returns(const Capsule& capsule, Values ranges, const double* units) {
  ScanReturns returns{{}, kInf, false};
  double least = kInf;  // of the squared distances: the root is monotonic
  for (size_t k = 0; k < ranges.size; ++k) {
    const double r = ranges[k];
    if (!valid_beam(r)) continue;
    returns.seeing = true;
    if (!std::isfinite(r)) continue;
    const double x = r * units[2 * k], y = r * units[2 * k + 1];
    returns.points.push_back(x);
    returns.points.push_back(y);
    least = np_minimum(least, segment_squared_distance(capsule, x, y));
  }
  if (!returns.points.empty()) returns.clearance = std::sqrt(least) - capsule.radius;
  return returns;
}

bool motion_samples_fit(long num_ranges, double rotation, double t_x, double t_y) {
  if (num_ranges < 1 || !std::isfinite(rotation) || !std::isfinite(t_x) || !std::isfinite(t_y))
    return false;
  const double turn_steps = std::fabs(rotation) / (2.0 * kPi / static_cast<double>(num_ranges));
  return !(turn_steps > 1e7 || std::hypot(t_x, t_y) / 0.01 > 1e7);
}

bool motion_allowed(const Capsule& capsule, const double* points, size_t count, double now,
                    long num_ranges, double rotation, double t_x, double t_y,
                    double stop_clearance) {
  const double travel = std::hypot(t_x, t_y);
  if (now - travel - std::fabs(rotation) * capsule.reach() >= stop_clearance) return true;
  // Sampled at least every beam spacing of turn and every 1 cm of travel.
  const double turn_steps = std::ceil(std::fabs(rotation) / (2.0 * kPi / static_cast<double>(num_ranges)));
  const double travel_steps = std::ceil(travel / 0.01);
  const double steps = py_max(py_max(1.0, turn_steps), travel_steps);
  const long total = static_cast<long>(steps);
  double least = kInf;  // the least squared distance to the segment, over all
  for (long i = 1; i <= total; ++i) {
    const double fraction = static_cast<double>(i) / steps;
    const double angle = -rotation * fraction;
    const double c = std::cos(angle), s = std::sin(angle);
    const double move_x = fraction * t_x, move_y = fraction * t_y;
    for (size_t j = 0; j < count; ++j) {
      const double d_x = points[2 * j] - move_x;
      const double d_y = points[2 * j + 1] - move_y;
      least = np_minimum(least, segment_squared_distance(capsule, c * d_x - s * d_y,
                                                         s * d_x + c * d_y));
    }
  }
  const double after = std::sqrt(least) - capsule.radius;
  return !(after < stop_clearance && after < now);
}

void translation_scale(Values ranges, const double* contour, double direction, double half_width,
                       double stop_clearance, double slow_clearance, double* scale,
                       long* status) {
  double nearest = 0.0;
  if (!sector_clearance(ranges, contour, direction, half_width, &nearest)) {
    *scale = 0.0, *status = kStoppedBlackout;
  } else if (nearest <= stop_clearance) {
    *scale = 0.0, *status = kStoppedObstacle;
  } else if (nearest >= slow_clearance) {
    *scale = 1.0, *status = kOk;
  } else {
    *scale = (nearest - stop_clearance) / (slow_clearance - stop_clearance);
    *status = kSlowed;
  }
}

}  // namespace fpm
