// fpm_drake/fpm/capsule.py: the capsule's signed distance and swept_clearance.
#include <cmath>

#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

double Capsule::reach() const { return radius + py_max(left, right); }

double segment_squared_distance(const Capsule& capsule, double x, double y) {
  // y_on_segment = np.minimum(np.maximum(y, -CR), CL); norm(x, y − y_on_segment)
  const double d = y - np_clip(y, -capsule.right, capsule.left);
  return x * x + d * d;
}

// The distance to the segment P_R P_L minus Ca: negative inside the capsule
// of eqs. (1)–(3).
double capsule_signed_distance(const Capsule& capsule, double x, double y) {
  return std::sqrt(segment_squared_distance(capsule, x, y)) - capsule.radius;
}

static inline double squared_norm(double x, double y) { return x * x + y * y; }

void swept_clearance(const Capsule& capsule, const Obstacles& obstacles, Values headings,
                     double direction, double travel, double exact_below, double* out) {
  const size_t k_count = headings.size;
  const double u_x = std::cos(direction), u_y = std::sin(direction);
  const bool bounded = std::isfinite(exact_below);
  const double capsule_reach = capsule.reach();
  // Travel coordinates of the obstacles kept (a along the direction, b to its left).
  std::vector<double> a_q, b_q, r;
  a_q.reserve(obstacles.count);
  b_q.reserve(obstacles.count);
  r.reserve(obstacles.count);
  for (size_t j = 0; j < obstacles.count; ++j) {
    const double px = obstacles.x(j), py = obstacles.y(j), rj = obstacles.radii[j];
    const double a = px * u_x + py * u_y;
    const double b = -px * u_y + py * u_x;
    if (bounded) {
      const double reach = capsule_reach + exact_below + rj;
      if (!(std::fabs(b) < reach && a > -reach && a < travel + reach)) continue;
    }
    a_q.push_back(a);
    b_q.push_back(b);
    r.push_back(rj);
  }
  for (size_t k = 0; k < k_count; ++k) out[k] = kInf;
  const size_t m = a_q.size();
  if (m == 0) return;
  if (std::isinf(travel)) {
    double a_max = std::fabs(a_q[0]), b_max = std::fabs(b_q[0]);
    for (size_t j = 1; j < m; ++j) {
      a_max = np_maximum(a_max, std::fabs(a_q[j]));
      b_max = np_maximum(b_max, std::fabs(b_q[j]));
    }
    travel = 2.0 * (a_max + b_max) + capsule_reach + 1.0;
  }
  const double grow = capsule.radius + exact_below;
  for (size_t k = 0; k < k_count; ++k) {
    const double turn = direction - headings[k];
    const double ey_a = std::sin(turn), ey_b = std::cos(turn);
    const double a_l = capsule.left * ey_a, b_l = capsule.left * ey_b;
    const double a_r = -capsule.right * ey_a, b_r = -capsule.right * ey_b;
    const double b_low = np_minimum(b_l, b_r), b_high = np_maximum(b_l, b_r);
    double a_low = 0.0, a_high = 0.0;
    if (bounded) {
      a_low = np_minimum(a_l, a_r) - grow;
      a_high = np_maximum(a_l, a_r) + (travel + grow);
    }
    const double d_a = a_l - a_r, d_b = b_l - b_r;
    const double length2 = np_maximum(d_a * d_a + d_b * d_b, 1e-18);
    const double span = std::fabs(d_b) > 1e-12 ? d_b : 1e-12;
    double result = out[k];
    for (size_t j = 0; j < m; ++j) {
      const double a = a_q[j], b = b_q[j], rj = r[j];
      if (bounded && !(a > a_low - rj && a < a_high + rj && b > (b_low - grow) - rj &&
                       b < (b_high + grow) + rj))
        continue;
      const double along = ((a - a_r) * d_a + (b - b_r) * d_b) / length2;
      const double s_start = np_clip(along, 0.0, 1.0);
      const double s_end = np_clip(along - travel * d_a / length2, 0.0, 1.0);
      const double squared = np_minimum(
          np_minimum(squared_norm(a - (a_r + s_start * d_a), b - (b_r + s_start * d_b)),
                     squared_norm(a - (a_r + travel + s_end * d_a), b - (b_r + s_end * d_b))),
          np_minimum(squared_norm(a - np_clip(a, a_r, a_r + travel), b - b_r),
                     squared_norm(a - np_clip(a, a_l, a_l + travel), b - b_l)));
      const double distance = std::sqrt(squared);
      const double a_segment = a_r + (b - b_r) / span * d_a;
      const bool inside = b >= b_low && b <= b_high && a >= a_segment && a <= a_segment + travel;
      result = np_minimum(result, (inside ? 0.0 : distance) - capsule.radius - rj);
    }
    out[k] = result;
  }
  for (size_t k = 0; k < k_count; ++k)
    if (std::isnan(headings[k])) out[k] = kNaN;
}

}  // namespace fpm
