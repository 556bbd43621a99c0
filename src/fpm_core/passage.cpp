// fpm_drake/fpm/passage.py: align (after applies(params)).
#include <algorithm>
#include <cmath>

#include "constants.hpp"
#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

// np.sign(x) == side
bool on_side(double x, long side) {
  const double sign = x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : (x == 0.0 ? 0.0 : kNaN));
  return sign == static_cast<double>(side);
}

// _candidate_headings
std::vector<double> candidate_headings(long count, double direction) {
  const long size = std::max(count, 36L);
  const double* grid = cached_grid(size);
  std::vector<double> headings(grid, grid + size);
  headings.push_back(wrap_angle(direction + 0.5 * kPi));
  headings.push_back(wrap_angle(direction + -0.5 * kPi));
  return headings;
}

}  // namespace

AlignmentResult align(long num_directions, const Capsule& capsule, const Obstacles& obstacles,
                      double g_x, double g_y, double goal_distance, double usual_heading,
                      double current_best, const AlignmentInput& state, const double* mu_goal,
                      const double* mu_obstacle_narrow, const PassageParams& p) {
  const long n = num_directions;
  const size_t size = static_cast<size_t>(n);
  const double d_s = p.safety_distance;
  // The obstacles within the sensing range.
  std::vector<double> xy, radii;
  for (size_t j = 0; j < obstacles.count; ++j) {
    if (std::hypot(obstacles.x(j), obstacles.y(j)) < p.sensing_range) {
      xy.push_back(obstacles.x(j));
      xy.push_back(obstacles.y(j));
      radii.push_back(obstacles.radii[j]);
    }
  }
  const Obstacles in_range{xy.data(), radii.data(), radii.size()};
  std::vector<double> goal, narrow;
  if (mu_goal == nullptr) {
    goal.resize(size);
    goal_pmf(n, g_x, g_y, goal_distance, p.epsilon, p.eta, goal.data());
    mu_goal = goal.data();
  }
  if (mu_obstacle_narrow == nullptr) {
    narrow.resize(size);
    obstacle_pmfs(n, {Capsule{capsule.radius, 0.0, 0.0}}, in_range, d_s, p.sensing_range, kInf,
                  narrow.data());
    mu_obstacle_narrow = narrow.data();
  }
  std::vector<double> mu_mix(size);
  for (size_t k = 0; k < size; ++k) mu_mix[k] = mu_goal[k] * mu_obstacle_narrow[k];
  const double previous = state.aligning ? state.narrow_direction : kNaN;
  const double goal_bearing = std::atan2(g_y, g_x);
  const double* directions = cached_grid(n);
  const long index = defuzzify(directions, mu_mix.data(), n, goal_bearing, previous,
                               kNarrowHysteresis);
  const double direction = directions[index];
  const double grade = mu_mix[static_cast<size_t>(index)];
  // kept = AlignmentState(False, 0, direction)
  AlignmentResult none{false, 0.0, false, 0, false, direction, grade, kInf};
  if (!state.aligning && !(std::fabs(wrap_angle(direction - goal_bearing)) <= 0.5 * kPi))
    return none;  // a retreat (leads_toward)
  const double exact = d_s + py_max(p.margin, p.exit_margin) + 0.01;
  const double reach = p.horizon;
  auto clearances = [&](const std::vector<double>& candidates) {
    std::vector<double> out(candidates.size());
    swept_clearance(capsule, in_range, Values{candidates.data(), candidates.size()}, direction,
                    reach, exact, out.data());
    return out;
  };
  std::vector<double> headings, clearance;
  double now, usual;
  if (state.aligning) {
    headings = candidate_headings(p.num_headings, direction);
    if (state.side != 0) {
      std::vector<double> side_only;
      for (const double h : headings)
        if (on_side(wrap_angle(h - usual_heading), state.side)) side_only.push_back(h);
      headings.swap(side_only);
    }
    std::vector<double> all{0.0, usual_heading};
    all.insert(all.end(), headings.begin(), headings.end());
    const std::vector<double> swept = clearances(all);
    now = swept[0];
    usual = swept[1];
    clearance.assign(swept.begin() + 2, swept.end());
  } else {
    const std::vector<double> swept = clearances({0.0, usual_heading});
    now = swept[0];
    usual = swept[1];
  }
  none.clearance_now = now;
  const bool holding = state.aligning && state.travelled < p.min_travel;
  if (!holding && usual >= d_s + (state.aligning ? p.exit_margin : 0.0)) return none;
  long side;
  double needed;
  if (!state.aligning) {
    if (now < d_s && grade < current_best + p.enter_gain) return none;
    side = 0;
    needed = d_s;
    headings = candidate_headings(p.num_headings, direction);
    clearance = clearances(headings);
  } else {
    side = state.side;
    needed = d_s - p.slack;
  }
  const size_t count = headings.size();
  std::vector<double> offset(count);
  std::vector<char> allowed(count);
  bool any = false;
  for (size_t k = 0; k < count; ++k) {
    offset[k] = wrap_angle(headings[k] - usual_heading);
    allowed[k] = clearance[k] >= needed && (side == 0 || on_side(offset[k], side));
    any = any || allowed[k];
  }
  if (!any) return none;
  // Nearest the usual heading, preferring those that keep the margin beyond
  // d_s, then those that keep d_s.
  const double tiers[3] = {d_s + p.margin, d_s, needed};
  std::vector<size_t> pool;
  for (const double tier : tiers) {
    pool.clear();
    for (size_t k = 0; k < count; ++k)
      if (allowed[k] && clearance[k] >= tier) pool.push_back(k);
    if (!pool.empty()) break;
  }
  std::vector<double> distance(pool.size());
  for (size_t i = 0; i < pool.size(); ++i) distance[i] = std::fabs(offset[pool[i]]);
  const size_t k = pool[static_cast<size_t>(np_argmin(distance.data(), static_cast<long>(distance.size())))];
  if (side == 0) side = offset[k] >= 0.0 ? 1 : -1;
  return AlignmentResult{true, headings[k], true, side, true, direction, grade, now};
}

}  // namespace fpm
