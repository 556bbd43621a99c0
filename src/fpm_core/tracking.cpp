// fpm_drake/fpm/tracking.py: one step of the obstacle tracker (update_tracks).
#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

// A candidate pair of _greedy_matches: a track, a detection, their distance.
struct Pair {
  double distance;
  size_t track, detection;
};

}  // namespace

TrackUpdate update_tracks(const TrackTable& tracks, const double* centres, const double* radii,
                          const bool* agent, size_t detections, double t,
                          const TrackerParams& params) {
  // No news for longer than forget_after: only the tracks seen within it
  // (Tracks.select) are matched to what is seen now.
  std::vector<size_t> rows;
  const bool forgets = t - tracks.stamp > params.forget_after;
  for (size_t i = 0; i < tracks.count; ++i)
    if (!forgets || t - tracks.last_seen[i] <= params.forget_after) rows.push_back(i);
  const size_t n = rows.size();
  TrackUpdate out;
  out.ids.resize(n);
  out.position.resize(2 * n);
  out.velocity.resize(2 * n);
  out.radius.resize(n);
  out.last_seen.resize(n);
  out.hits.resize(n);
  out.agent.resize(n);
  std::vector<double> dt(n), predicted(2 * n);
  // coast(tracks, t): each moved at its velocity from the stamp (unless no time passed).
  const double elapsed = t - tracks.stamp;
  for (size_t r = 0; r < n; ++r) {
    const size_t i = rows[r];
    out.ids[r] = tracks.ids[i];
    out.velocity[2 * r] = tracks.velocity[2 * i];
    out.velocity[2 * r + 1] = tracks.velocity[2 * i + 1];
    out.radius[r] = tracks.radius[i];
    out.last_seen[r] = tracks.last_seen[i];
    out.hits[r] = tracks.hits[i];
    out.agent[r] = tracks.agent[i];
    dt[r] = np_maximum(t - tracks.last_seen[i], 1e-6);
    for (size_t a = 0; a < 2; ++a)
      predicted[2 * r + a] = elapsed == 0.0 ? tracks.position[2 * i + a]
                                            : tracks.position[2 * i + a] +
                                                  tracks.velocity[2 * i + a] * elapsed;
  }
  out.position = predicted;
  // _greedy_matches: the pairs within each track's gate (row-major), nearest
  // first (a stable sort), each track and detection matched once.
  std::vector<char> matched(detections, 0);
  if (n && detections) {
    std::vector<Pair> pairs;
    for (size_t r = 0; r < n; ++r) {
      const double gate = params.gate + params.max_speed * dt[r];
      for (size_t j = 0; j < detections; ++j) {
        const double d = std::hypot(predicted[2 * r] - centres[2 * j],
                                    predicted[2 * r + 1] - centres[2 * j + 1]);
        if (d <= gate) pairs.push_back(Pair{d, r, j});
      }
    }
    std::stable_sort(pairs.begin(), pairs.end(),
                     [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
    std::vector<char> used(n, 0);
    for (const Pair& pair : pairs) {
      const size_t r = pair.track, j = pair.detection;
      if (used[r] || matched[j]) continue;
      used[r] = matched[j] = 1;
      // The alpha-beta filter; the speed capped at max_speed.
      const double res_x = centres[2 * j] - predicted[2 * r];
      const double res_y = centres[2 * j + 1] - predicted[2 * r + 1];
      out.position[2 * r] = predicted[2 * r] + params.alpha * res_x;
      out.position[2 * r + 1] = predicted[2 * r + 1] + params.alpha * res_y;
      const double gain = params.beta / dt[r];
      double v_x = out.velocity[2 * r] + gain * res_x;
      double v_y = out.velocity[2 * r + 1] + gain * res_y;
      const double cap = np_minimum(1.0, params.max_speed / np_maximum(std::hypot(v_x, v_y), 1e-12));
      out.velocity[2 * r] = v_x * cap;
      out.velocity[2 * r + 1] = v_y * cap;
      out.radius[r] = np_maximum(0.8 * out.radius[r], radii[j]);
      out.last_seen[r] = t;
      out.hits[r] += 1;
      out.agent[r] = agent[j];  // what it was last seen as
    }
  }
  // Drop the tracks unseen for forget_after; a new track for every
  // unmatched detection.
  size_t kept = 0;
  for (size_t r = 0; r < n; ++r) {
    if (!(t - out.last_seen[r] <= params.forget_after)) continue;
    out.ids[kept] = out.ids[r];
    out.position[2 * kept] = out.position[2 * r];
    out.position[2 * kept + 1] = out.position[2 * r + 1];
    out.velocity[2 * kept] = out.velocity[2 * r];
    out.velocity[2 * kept + 1] = out.velocity[2 * r + 1];
    out.radius[kept] = out.radius[r];
    out.last_seen[kept] = out.last_seen[r];
    out.hits[kept] = out.hits[r];
    out.agent[kept] = out.agent[r];
    ++kept;
  }
  out.ids.resize(kept);
  out.position.resize(2 * kept);
  out.velocity.resize(2 * kept);
  out.radius.resize(kept);
  out.last_seen.resize(kept);
  out.hits.resize(kept);
  out.agent.resize(kept);
  out.next_id = tracks.next_id;
  for (size_t j = 0; j < detections; ++j) {
    if (matched[j]) continue;
    out.ids.push_back(out.next_id++);
    out.position.push_back(centres[2 * j]);
    out.position.push_back(centres[2 * j + 1]);
    out.velocity.push_back(0.0);
    out.velocity.push_back(0.0);
    out.radius.push_back(radii[j]);
    out.last_seen.push_back(t);
    out.hits.push_back(1);
    out.agent.push_back(agent[j]);
  }
  return out;
}

}  // namespace fpm
