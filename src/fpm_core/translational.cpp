// fpm_drake/fpm/translational.py: eqs. (4)–(15), the finite move's notches,
// the flat front, defuzzification, the final approach and recede.
#include <algorithm>
#include <cmath>

#include "constants.hpp"
#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

// One obstacle's arc for one capsule: bearing(P_O→Q_O) and the arc's ends
// relative to it (_blocked_arcs), with what the flat front needs.
struct Arc {
  double low, high;
  double front;  // y beyond the segment's ends
  bool cut;      // the move cuts an end circle's notch short
};

// _blocked_arcs for one (capsule, obstacle) pair: for each end-circle centre
// P ∈ {P_L, P_R}, the offset φ_L, φ_R of bearing(P→Q_O) from bearing(P_O→Q_O)
// (eqs. 4–5, eq. 10's bearing) and the half-width φ'_P of eqs. (6)–(7) with
// D = Ca + r_o + d_s (eq. 9); with a finite move the half-width of the circle
// of radius D about the move's end where the tangent point lies beyond it.
Arc blocked_arc(const Capsule& capsule, double x, double y, double r_squared, double D,
                double safety_distance, double travel) {
  const double c[2] = {capsule.left, -capsule.right};
  double offset[2], half_width[2], dist[2];
  bool far[2];
  for (int e = 0; e < 2; ++e) {
    const double c_y = c[e] * y;
    const double dot = r_squared - c_y;
    dist[e] = std::sqrt(np_maximum(dot - c_y + c[e] * c[e], 0.0));
    offset[e] = std::atan2(-c[e] * x, dot);
    far[e] = D < dist[e];
    const double argument =
        far[e] ? D / np_maximum(dist[e], D)
               : np_clip((dist[e] - safety_distance) / (D - safety_distance), -1.0, 1.0);
    half_width[e] = std::asin(argument);
    if (!far[e]) half_width[e] = kPi - half_width[e];  // eqs. (6)–(7)
  }
  Arc arc{0.0, 0.0, 0.0, false};
  if (std::isinf(travel)) {
    arc.low = np_minimum(offset[0] - half_width[0], offset[1] - half_width[1]);
    arc.high = np_maximum(offset[0] + half_width[0], offset[1] + half_width[1]);
    return arc;
  }
  const double left = c[0], right = -c[1];
  arc.front = y - np_clip(y, -right, left);
  const double segment_squared = x * x + arc.front * arc.front;
  bool gone[2] = {false, false};
  for (int e = 0; e < 2; ++e) {
    const bool beyond = far[e] && (dist[e] * dist[e] - D * D > travel * travel) &&
                        (segment_squared >= D * D);
    if (!beyond) continue;
    arc.cut = true;
    const double rho = dist[e], reach = D, move = travel;
    half_width[e] = std::acos(
        np_clip((rho * rho + (move * move - reach * reach)) / (2.0 * move * rho), -1.0, 1.0));
    gone[e] = rho >= move + reach;
  }
  arc.low = np_minimum(gone[0] ? kInf : offset[0] - half_width[0],
                       gone[1] ? kInf : offset[1] - half_width[1]);
  arc.high = np_maximum(gone[0] ? -kInf : offset[0] + half_width[0],
                        gone[1] ? -kInf : offset[1] + half_width[1]);
  return arc;
}

// _flat_front_arcs for one (capsule, obstacle) pair it selected; both_sides
// is the reference's ``travel > D.min()`` over all the pairs selected.
void flat_front_arc(const Capsule& capsule, double x, double y, double D, double travel,
                    bool both_sides, double* low, double* high) {
  const double low_y = -capsule.right, high_y = capsule.left;
  const double nearer = std::copysign(D, x);
  double front_low = kNaN, front_high = kNaN;
  bool first = true;
  for (int s = 0; s < (both_sides ? 2 : 1); ++s) {
    const double side = s == 0 ? nearer : -nearer;
    const double across = x - side;
    const double half_squared = travel * travel - across * across;
    const double root = std::sqrt(np_maximum(half_squared, 0.0));
    for (int row = 0; row < 2; ++row) {  // below (−1), then above (+1)
      const double crossing_y = np_clip(y + (row == 0 ? -1.0 : 1.0) * root, low_y, high_y);
      const double v_y = y - crossing_y;
      double offset = std::atan2(x * v_y - y * across, x * across + y * v_y);
      if (s == 1 && !(half_squared >= 0.0)) offset = kNaN;
      if (first) {
        front_low = front_high = offset;
        first = false;
      } else {
        front_low = np_fmin(front_low, offset);
        front_high = np_fmax(front_high, offset);
      }
    }
  }
  *low = np_minimum(*low, front_low);
  *high = np_maximum(*high, front_high);
}

}  // namespace

void obstacle_pmfs(long num_directions, const std::vector<Capsule>& capsules,
                   const Obstacles& obstacles, double safety_distance, double sensing_range,
                   double travel, double* out) {
  const long n_dir = num_directions;
  const size_t K = capsules.size();
  std::fill(out, out + K * static_cast<size_t>(n_dir), 1.0);
  const size_t n = obstacles.count;
  if (n == 0) return;
  const bool finite = !std::isinf(travel);
  double offset = 0.0;
  if (finite) {
    offset = py_max(capsules[0].left, capsules[0].right);
    for (size_t k = 1; k < K; ++k) offset = py_max(offset, py_max(capsules[k].left, capsules[k].right));
  }
  // The obstacles kept (all for ever; those a move of that length comes near).
  std::vector<size_t> kept;
  kept.reserve(n);
  std::vector<double> distance(n);
  for (size_t j = 0; j < n; ++j) {
    const double x = obstacles.x(j), y = obstacles.y(j);
    distance[j] = std::sqrt(x * x + y * y);
    if (finite) {
      double d_max = obstacles.radii[j] + (capsules[0].radius + safety_distance);
      for (size_t k = 1; k < K; ++k)
        d_max = np_maximum(d_max, obstacles.radii[j] + (capsules[k].radius + safety_distance));
      if (!(distance[j] <= travel + (d_max + offset))) continue;
    }
    kept.push_back(j);
  }
  if (kept.empty()) return;
  const size_t m = kept.size();
  // Per (capsule, obstacle): the arc, then (finite move) the flat front.
  std::vector<Arc> arcs(K * m);
  std::vector<double> D(K * m), depth(K * m), bearing(m);
  for (size_t i = 0; i < m; ++i) {
    const size_t j = kept[i];
    const double x = obstacles.x(j), y = obstacles.y(j);
    bearing[i] = std::atan2(y, x);
    for (size_t k = 0; k < K; ++k) {
      const double d = obstacles.radii[j] + (capsules[k].radius + safety_distance);
      D[k * m + i] = d;
      depth[k * m + i] = np_clip(  // eq. (8)
          (sensing_range - distance[j]) / np_maximum(sensing_range - d, 1e-12), 0.0, 1.0);
      arcs[k * m + i] = blocked_arc(capsules[k], x, y, x * x + y * y, d, safety_distance, travel);
    }
  }
  if (finite) {
    // _flat_front_arcs: the pairs whose notch the move cut and whose Q_O lies
    // within L of the nearer side; the farther side only if L > min D of them.
    std::vector<size_t> selected;
    double d_min = kInf;
    for (size_t k = 0; k < K; ++k) {
      for (size_t i = 0; i < m; ++i) {
        const Arc& arc = arcs[k * m + i];
        if (!arc.cut) continue;
        const double aside = std::fabs(obstacles.x(kept[i])) - D[k * m + i];
        if (aside * aside + arc.front * arc.front < travel * travel) {
          selected.push_back(k * m + i);
          d_min = std::min(d_min, D[k * m + i]);
        }
      }
    }
    const bool both_sides = !selected.empty() && travel > d_min;
    for (const size_t pair : selected) {
      const size_t k = pair / m, i = pair % m;
      const size_t j = kept[i];
      flat_front_arc(capsules[k], obstacles.x(j), obstacles.y(j), D[pair], travel, both_sides,
                     &arcs[pair].low, &arcs[pair].high);
    }
    // Obstacles no move of that length comes near: no notch.
    for (size_t pair = 0; pair < K * m; ++pair) {
      if (arcs[pair].low > arcs[pair].high) {
        depth[pair] = 0.0;
        arcs[pair].low = arcs[pair].high = 0.0;
      }
    }
  }
  // Grid direction k is ψ_k = −π + k·step: the arc covers first … last (mod N);
  // max_over_arcs, then 1 − the deepest notch: the notches' min (eq. 11).
  const double scale = static_cast<double>(n_dir) / (2.0 * kPi);
  const double first_shift = kPi * scale - kArcEdgeTolerance;
  const double last_shift = kPi * scale + kArcEdgeTolerance;
  std::vector<double> deepest(static_cast<size_t>(n_dir));
  for (size_t k = 0; k < K; ++k) {
    std::fill(deepest.begin(), deepest.end(), 0.0);
    for (size_t i = 0; i < m; ++i) {
      const Arc& arc = arcs[k * m + i];
      const double first = std::ceil((bearing[i] + arc.low) * scale + first_shift);
      const double last = std::floor((bearing[i] + arc.high) * scale + last_shift);
      const double length = np_minimum(last - first + 1.0, static_cast<double>(n_dir));
      if (!(length >= 1.0)) continue;  // an empty arc covers nothing
      const long count = static_cast<long>(length);
      long index = floor_mod(first, n_dir);
      const double value = depth[k * m + i];
      for (long t = 0; t < count; ++t) {
        deepest[static_cast<size_t>(index)] = np_maximum(deepest[static_cast<size_t>(index)], value);
        if (++index == n_dir) index = 0;
      }
    }
    double* row = out + k * static_cast<size_t>(n_dir);
    for (long d = 0; d < n_dir; ++d) row[d] = 1.0 - deepest[static_cast<size_t>(d)];
  }
}

// μ_g^t, eqs. (12)–(13): g_a = min(1, ‖r_rg‖/ε), g_b = η·g_a, a triangle.
void goal_pmf(long num_directions, double g_x, double g_y, double goal_distance, double epsilon,
              double eta, double* out) {
  const double g_a = py_min(1.0, goal_distance / epsilon);
  const double g_b = eta * g_a;
  const double peak_direction = wrap_angle(std::atan2(g_y, g_x));
  const double* psi = cached_grid(num_directions);
  for (long k = 0; k < num_directions; ++k) {
    double distance = std::fabs(psi[k] - peak_direction);
    distance = np_minimum(distance, 2.0 * kPi - distance);
    out[k] = g_a - (g_a - g_b) * distance / kPi;
  }
}

// φ_out = argmax μ_mix (eq. 15), ties within kTieTolerance to the goal's
// bearing, then the front, then the lowest index; hysteresis around the
// previous choice.
long defuzzify(const double* directions, const double* mu_mix, long n, double preferred_direction,
               double previous_direction, double hysteresis) {
  long best = np_argmax(mu_mix, n);
  const double threshold = mu_mix[best] - kTieTolerance;
  long tied_count = 0;
  for (long i = 0; i < n; ++i)
    if (mu_mix[i] >= threshold) ++tied_count;
  if (tied_count > 1) {
    // np.lexsort((tied, |ψ|, |wrap(ψ − preferred)|))[0]: the least by the
    // last key, then the middle one, then the index.
    long winner = -1;
    double key1 = 0.0, key2 = 0.0;
    for (long i = 0; i < n; ++i) {
      if (!(mu_mix[i] >= threshold)) continue;
      const double k1 = std::fabs(wrap_angle(directions[i] - preferred_direction));
      const double k2 = std::fabs(directions[i]);
      if (winner < 0 || npy_less(k1, key1) || (!npy_less(key1, k1) && npy_less(k2, key2))) {
        winner = i;
        key1 = k1;
        key2 = k2;
      }
    }
    best = winner;
  }
  if (std::isnan(previous_direction) || !std::isfinite(previous_direction) || hysteresis <= 0.0)
    return best;
  const long centre = grid_index(previous_direction, n);
  const long half = neighbourhood_half(kHysteresisWindow, n);
  long kept = -1;
  for (long o = -half; o <= half; ++o) {
    const long index = wrap_index(centre, o, n);
    if (kept < 0) {
      kept = index;
      if (std::isnan(mu_mix[index])) break;
      continue;
    }
    if (std::isnan(mu_mix[index])) {
      kept = index;
      break;
    }
    if (mu_mix[index] > mu_mix[kept]) kept = index;
  }
  if (mu_mix[kept] >= (1.0 - hysteresis) * mu_mix[best]) return kept;
  return best;
}

namespace {

// The least signed distance from the obstacles (centres minus a move) to the
// capsule, less their radii (np.min(capsule_signed_distance(...) − radii)).
double least_clearance(const Capsule& capsule, const std::vector<double>& xy,
                       const std::vector<double>& radii, double move_x, double move_y) {
  double least = kInf;
  for (size_t j = 0; j < radii.size(); ++j) {
    const double value =
        capsule_signed_distance(capsule, xy[2 * j] - move_x, xy[2 * j + 1] - move_y) - radii[j];
    least = np_minimum(least, value);
  }
  return least;
}

// recede_direction; false for the reference's None.
bool recede_direction(const Capsule& capsule, const Obstacles& obstacles, double g_x, double g_y,
                      double goal_distance, const double* mu_obstacle, long n,
                      const TranslationalParams& t, double* direction) {
  if (t.recede_speed <= 0.0 || goal_distance <= t.goal_snap_radius) return false;
  for (long k = 0; k < n; ++k)
    if (mu_obstacle[k] != 0.0) return false;  // mu_obstacle.any() (NaN counts)
  std::vector<double> xy, radii;
  for (size_t j = 0; j < obstacles.count; ++j) {
    if (std::isfinite(obstacles.x(j)) && std::isfinite(obstacles.y(j)) &&
        std::isfinite(obstacles.radii[j])) {
      xy.push_back(obstacles.x(j));
      xy.push_back(obstacles.y(j));
      radii.push_back(obstacles.radii[j]);
    }
  }
  if (radii.empty()) return false;
  const double now = least_clearance(capsule, xy, radii, 0.0, 0.0);
  if (now >= t.safety_distance) return false;
  const double* psi = cached_grid(kRecedeDirections);
  const double step = py_max(t.safety_distance, capsule.radius);
  std::vector<double> after(kRecedeDirections);
  for (long i = 0; i < kRecedeDirections; ++i) {
    // capsule_signed_distance(p − move): (p_x − move_x, p_y − move_y)
    after[static_cast<size_t>(i)] = least_clearance(capsule, xy, radii, step * std::cos(psi[i]),
                                                    step * std::sin(psi[i]));
  }
  const double best = np_max(after.data(), after.size());
  if (best < now + 2.0 * kRecedeTolerance) return false;
  const double bearing = std::atan2(g_y, g_x);
  std::vector<long> pool;
  std::vector<double> offsets;
  for (long i = 0; i < kRecedeDirections; ++i) {
    if (!(after[static_cast<size_t>(i)] >= best - kRecedeTolerance)) continue;
    pool.push_back(i);
    offsets.push_back(std::fabs(wrap_angle(psi[i] - bearing)));
  }
  if (pool.empty()) return false;  // only with NaN clearances, which finite inputs never give
  const long chosen = pool[static_cast<size_t>(np_argmin(offsets.data(), static_cast<long>(offsets.size())))];
  *direction = psi[chosen];
  return true;
}

// swept_clearance of one heading (0, straight ahead) over some obstacles.
double clearance_along(const Capsule& capsule, const std::vector<double>& xy,
                       const std::vector<double>& radii, double direction, double travel,
                       double exact_below) {
  const double heading = 0.0;
  double result = 0.0;
  swept_clearance(capsule, Obstacles{xy.data(), radii.data(), radii.size()}, Values{&heading, 1},
                  direction, travel, exact_below, &result);
  return result;
}

// final_approach; false for the reference's None.
bool final_approach(const Capsule& capsule, const Obstacles& obstacles, double g_x, double g_y,
                    double distance, const TranslationalParams& t, double* speed) {
  if (distance > t.approach_radius || distance == 0.0) return false;
  const double bearing = std::atan2(g_y, g_x);
  const double exact = t.safety_distance + 0.01;
  const std::vector<double> xy(obstacles.xy, obstacles.xy + 2 * obstacles.count);
  const std::vector<double> radii(obstacles.radii, obstacles.radii + obstacles.count);
  const double now = clearance_along(capsule, xy, radii, bearing, 0.0, exact);
  const double moving = clearance_along(capsule, xy, radii, bearing, distance, exact);
  if (moving < py_min(t.safety_distance, now) - 1e-9) {
    std::vector<double> near_xy, near_r, rest_xy, rest_r;
    double there = kInf;
    bool any = false;
    for (size_t j = 0; j < obstacles.count; ++j) {
      const double at_goal =
          capsule_signed_distance(capsule, obstacles.x(j) - g_x, obstacles.y(j) - g_y) -
          obstacles.radii[j];
      const bool by_goal = at_goal < t.safety_distance;
      auto& to_xy = by_goal ? near_xy : rest_xy;
      auto& to_r = by_goal ? near_r : rest_r;
      to_xy.push_back(obstacles.x(j));
      to_xy.push_back(obstacles.y(j));
      to_r.push_back(obstacles.radii[j]);
      if (by_goal) any = true;
      there = np_minimum(there, at_goal);
    }
    if (!any) return false;
    if (!(there > 0.0)) return false;
    const double rest = clearance_along(capsule, rest_xy, rest_r, bearing, distance, exact);
    const double near = clearance_along(capsule, near_xy, near_r, bearing, distance, exact);
    if (rest < py_min(t.safety_distance, now) - 1e-9 ||
        near < py_min(py_min(t.safety_distance, now), there) - 1e-9)
      return false;
  }
  // approach_speed
  const double g_a = py_min(1.0, distance / t.epsilon);
  double v = g_a * (t.v_max - t.v_min) + t.v_min;
  if (t.approach_deceleration > 0.0) {
    const double braking =
        py_min(py_min(t.v_max, std::sqrt(2.0 * t.approach_deceleration * distance)),
               distance / t.control_period);
    v = py_max(v, braking);
  }
  *speed = v;
  return true;
}

}  // namespace

TranslationalResult translational_decision(long num_directions, const Capsule& capsule,
                                           const Obstacles& obstacles, double g_x, double g_y,
                                           double goal_distance, double travel,
                                           double previous_direction,
                                           const TranslationalParams& t, double* mu_goal,
                                           double* mu_obstacle, double* mu_mix,
                                           double* mu_narrow) {
  const long n = num_directions;
  const size_t size = static_cast<size_t>(n);
  std::vector<Capsule> capsules{capsule};
  if (mu_narrow != nullptr) capsules.push_back(Capsule{capsule.radius, 0.0, 0.0});  // narrow_outline
  const Buffer pmfs = buffer(capsules.size() * size);
  obstacle_pmfs(n, capsules, obstacles, t.safety_distance, t.sensing_range, travel, pmfs.get());
  std::copy(pmfs.get(), pmfs.get() + size, mu_obstacle);
  if (mu_narrow != nullptr) std::copy(pmfs.get() + size, pmfs.get() + 2 * size, mu_narrow);
  goal_pmf(n, g_x, g_y, goal_distance, t.epsilon, t.eta, mu_goal);
  for (size_t k = 0; k < size; ++k) mu_mix[k] = mu_goal[k] * mu_obstacle[k];  // eq. (14)
  const double bearing = std::atan2(g_y, g_x);
  double approach = 0.0;
  if (final_approach(capsule, obstacles, g_x, g_y, goal_distance, t, &approach))
    return TranslationalResult{bearing, approach, grid_index(bearing, n)};
  const double* directions = cached_grid(n);
  long index = defuzzify(directions, mu_mix, n, bearing, previous_direction, t.hysteresis);
  double v_out = mu_mix[index] * (t.v_max - t.v_min) + t.v_min;  // eq. (15)
  double recede = 0.0;
  if (recede_direction(capsule, obstacles, g_x, g_y, goal_distance, mu_obstacle, n, t, &recede)) {
    index = grid_index(recede, n);
    v_out = t.recede_speed;
  }
  return TranslationalResult{directions[index], v_out, index};
}

}  // namespace fpm
