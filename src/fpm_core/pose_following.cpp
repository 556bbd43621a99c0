// fpm_drake/fpm/guidance_step.py: following a pose path (follow_poses, with
// _progress, _turn_backs, _own_bins, _admissible_bins, _least_clearance).
#include <cmath>
#include <vector>

#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

constexpr double kMovingLength = 1e-9;  // _turn_backs: segments of no length

// _odd_wrap of an array element: angle − 2π·rint(angle / 2π).
double odd_wrap_array(double angle) { return angle - kTwoPi * std::nearbyint(angle / kTwoPi); }

// _turn_backs(path, start, stop): the segments that go back from the move
// before them, in order.
std::vector<long> turn_backs(const PosePathView& p, long start, long stop) {
  std::vector<long> backs;
  if (stop > p.points - 1) stop = p.points - 1;
  if (stop - start < 2) return backs;
  long previous = -1;
  for (long k = start; k < stop; ++k) {
    if (!(p.length[k] > kMovingLength)) continue;
    if (previous >= 0) {
      const double dot = p.segment[2 * previous] * p.segment[2 * k] +
                         p.segment[2 * previous + 1] * p.segment[2 * k + 1];
      if (dot < 0.0) backs.push_back(k);
    }
    previous = k;
  }
  return backs;
}

double progress(const PosePathView& p, double x, double y, double previous, double lookahead,
                double resolution) {
  const long segments = p.points - 1;
  if (segments == 0) return 0.0;
  long k0 = np_search_left(p.along, p.points, previous - resolution) - 1;
  if (k0 < 0) k0 = 0;
  long k1 = np_search_right(p.along, p.points, previous + lookahead);
  if (k1 > segments) k1 = segments;
  if (k1 < k0 + 1) k1 = k0 + 1;
  for (long b : turn_backs(p, k0, k1)) {
    if (p.along[b] > previous + resolution) {
      k1 = b > k0 + 1 ? b : k0 + 1;
      break;
    }
  }
  if (k0 >= segments) return kNaN;  // no segment to search (the reference raises)
  std::vector<double> t(static_cast<size_t>(k1 - k0)), gap(t.size());
  for (long k = k0; k < k1; ++k) {
    const double a_x = p.start[2 * k], a_y = p.start[2 * k + 1];
    const double d_x = p.segment[2 * k], d_y = p.segment[2 * k + 1];
    double s = ((x - a_x) * d_x + (y - a_y) * d_y) / (p.safe[k] * p.safe[k]);
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);  // np.clip (finite s)
    t[k - k0] = s;
    gap[k - k0] = std::hypot(a_x + s * d_x - x, a_y + s * d_y - y);
  }
  const long best = np_argmin(gap.data(), k1 - k0);
  return p.along[k0 + best] + t[best] * p.length[k0 + best];
}

double least_clearance(const PosePathView& p, long first_index, double s_carrot) {
  long first = np_search_left(p.along, p.points, p.along[first_index]);
  if (p.start_snapped && first < 1) first = 1;
  long last = np_search_right(p.along, p.points, s_carrot);
  if (last < first + 1) last = first + 1;
  if (last > p.poses) last = p.poses;
  if (last <= first) return kNaN;  // an empty stretch
  double least = p.clearance[first];
  for (long k = first + 1; k < last; ++k) least = np_minimum(least, p.clearance[k]);
  return least;
}

}  // namespace

PoseFollowingResult follow_poses(const PosePathView& p, double x, double y, double theta,
                                 double lookahead, double resolution, double previous,
                                 int heading_bins, double turn_tolerance, double* admissible) {
  PoseFollowingResult r{};
  const long n = p.poses, K = p.bins;
  r.progress = progress(p, x, y, previous, lookahead, resolution);
  r.valid = !std::isnan(r.progress);
  if (!r.valid) return r;
  const double s_here = r.progress;
  long i = np_search_right(p.along, p.points, s_here + 0.5 * resolution) - 1;
  if (i < 0) i = 0;
  long end = np_search_right(p.along, p.points, s_here + lookahead);
  if (end < i + 1) end = i + 1;
  const double total = p.along[p.points - 1];
  double s_carrot = s_here + lookahead;
  if (total < s_carrot) s_carrot = total;  // Python's min(a, b): b only if b < a
  bool held = false;
  const std::vector<long> backs = turn_backs(p, i, end - 1);
  if (!backs.empty()) {
    const double cusp = p.along[backs[0]];
    if (cusp < s_carrot) s_carrot = cusp, held = true;
  }
  bool constrained = false;
  for (long k = i; k < end && k < n; ++k) constrained = constrained || p.constrained[k];
  if (!constrained) {
    r.heading = kNaN;
    r.all_admissible = true;
    r.carrot = s_carrot;
    r.held = held;
    r.clearance = least_clearance(p, i, s_carrot);
    return r;
  }
  r.heading = std::remainder(p.X_WR[3 * (i + 1 < n ? i + 1 : n - 1) + 2], kTwoPi);
  // _own_bins: the pose path's bins within one bin of theta.
  const double step = kTwoPi / static_cast<double>(K);
  const double within = step * (1.0 + 1e-9);
  std::vector<long> own;
  for (long k = 0; k < K; ++k)
    if (std::fabs(odd_wrap_array(p.bin_headings[k] - theta)) <= within) own.push_back(k);
  bool use_leads = false;
  for (long a = i + 1; a < end; ++a) {
    const double off = std::fabs(odd_wrap_array(p.X_WR[3 * a + 2] - theta));
    bool leads = true;
    for (long k : own) leads = leads && p.leads_on[a * K + k];
    const bool binds = p.constrained[a] && !leads;
    if (binds && off > turn_tolerance) {
      if (p.along[a] < s_carrot) s_carrot = p.along[a], held = true, use_leads = true;
      break;
    }
  }
  long last = np_search_right(p.along, p.points, s_carrot);
  if (last < i + 1) last = i + 1;
  if (last > n) last = n;
  // _admissible_bins: each of the heading_bins as its nearest pose-path bin.
  const double centre_step = kTwoPi / static_cast<double>(heading_bins);
  for (int h = 0; h < heading_bins; ++h) {
    const double centre = static_cast<double>(h) * centre_step;
    long nearest = static_cast<long>(std::nearbyint(centre * static_cast<double>(K) / kTwoPi));
    nearest %= K;
    if (nearest < 0) nearest += K;
    bool all = true;
    for (long row = i; row < last; ++row) {
      const bool ok = p.admissible[row * K + nearest] &&
                      (!use_leads || p.leads_on[row * K + nearest]);
      all = all && ok;
    }
    admissible[h] = all ? 1.0 : 0.0;
  }
  r.all_admissible = false;
  r.carrot = s_carrot;
  r.held = held;
  r.clearance = least_clearance(p, i, s_carrot);
  return r;
}

}  // namespace fpm
