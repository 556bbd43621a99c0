// fpm_drake/fpm/planner/path_following.py: the carrot on a planned path.
#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

constexpr double kMinCarrotDistance = 0.5;  // path_following.MIN_CARROT_DISTANCE
constexpr double kLineOfSightSkip = 0.5;    // path_following.LINE_OF_SIGHT_SKIP

// The segment a path length falls in, clamped (Polyline.at / point_at).
long segment_at(const Polyline& line, double s) {
  const long last = static_cast<long>(line.segments) - 1;
  const long m = np_search_right(line.along.data, static_cast<long>(line.along.size), s) - 1;
  return m < 0 ? 0 : (m > last ? last : m);
}

}  // namespace

long long GridMap::cell(double x, double y) const {
  // GridSpec._rounded_xy; numpy's cast of a value beyond int64 (its minimum)
  // is outside the grid too.
  const double i = std::nearbyint((y - origin_y) / resolution);
  const double j = std::nearbyint((x - origin_x) / resolution);
  if (!(i >= 0.0 && i < static_cast<double>(rows) && j >= 0.0 && j < static_cast<double>(columns)))
    return -1;
  return static_cast<long long>(i) * columns + static_cast<long long>(j);
}

double GridMap::sample(double x, double y) const {
  // values[i, j] inside, ``outside`` (inf) beyond.
  const long long c = cell(x, y);
  return c < 0 ? kInf : values[c];
}

void nearest_on(const Polyline& line, double p_x, double p_y, long* segment, double* t) {
  // Each segment's nearest point, the first nearest of all.
  const size_t segments = line.segments;
  std::vector<double> fraction(segments), d(segments);
  for (size_t q = 0; q < segments; ++q) {
    const double a_x = line.start[2 * q], a_y = line.start[2 * q + 1];
    const double s_x = line.segment[2 * q], s_y = line.segment[2 * q + 1];
    fraction[q] = np_clip(
        ((p_x - a_x) * s_x + (p_y - a_y) * s_y) / (line.safe[q] * line.safe[q]), 0.0, 1.0);
    d[q] = std::hypot(a_x + fraction[q] * s_x - p_x, a_y + fraction[q] * s_y - p_y);
  }
  *segment = np_argmin(d.data(), static_cast<long>(segments));
  *t = fraction[static_cast<size_t>(*segment)];
}

CarrotResult carrot(const Polyline& line, double p_x, double p_y, double lookahead, double step,
                    const GridMap* map, double min_clearance) {
  long k;
  double t_k;
  nearest_on(line, p_x, p_y, &k, &t_k);
  const double s_here = line.along[static_cast<size_t>(k)] + t_k * line.length[k];
  const double end = line.along[line.along.size - 1];
  // The candidates: every ``step`` ahead up to the lookahead (Polyline.at).
  const long n = static_cast<long>(py_max(1.0, std::ceil(lookahead / step)));
  std::vector<double> arc(static_cast<size_t>(n)), c_x(arc.size()), c_y(arc.size());
  std::vector<long> on(arc.size());
  for (long i = 0; i < n; ++i) arc[i] = np_minimum(s_here + static_cast<double>(i + 1) * step, end);
  arc[n - 1] = py_min(s_here + lookahead, end);
  for (long i = 0; i < n; ++i) {
    const long m = segment_at(line, arc[i]);
    const double u = np_clip((arc[i] - line.along[m]) / line.safe[m], 0.0, 1.0);
    c_x[i] = line.start[2 * m] + u * line.segment[2 * m];
    c_y[i] = line.start[2 * m + 1] + u * line.segment[2 * m + 1];
    on[i] = m;
  }
  long choice = n - 1;
  if (map != nullptr) {
    // The line of sight to each candidate, sampled ``count`` times; the
    // first LINE_OF_SIGHT_SKIP of it not checked.
    // (None for a lookahead of less than -1 cell: every sight is clear.)
    const long count = std::max(0L, static_cast<long>(std::ceil(lookahead / map->resolution)) + 1);
    std::vector<double> distance(arc.size()), seen(arc.size() * static_cast<size_t>(count));
    std::vector<char> checked(seen.size());
    for (long i = 0; i < n; ++i) {
      const double o_x = c_x[i] - p_x, o_y = c_y[i] - p_y;
      distance[i] = std::hypot(o_x, o_y);
      for (long j = 0; j < count; ++j) {
        const double f = static_cast<double>(j + 1) / static_cast<double>(count);
        const size_t ij = static_cast<size_t>(i * count + j);
        seen[ij] = map->sample(p_x + f * o_x, p_y + f * o_y);
        checked[ij] = f * distance[i] > kLineOfSightSkip;
      }
    }
    // The last candidate whose sight keeps ``floor(i)`` all along, or -1.
    auto last_in_sight = [&](auto floor) {
      for (long i = n - 1; i >= 0; --i) {
        bool clear = true;
        for (long j = 0; j < count && clear; ++j) {
          const size_t ij = static_cast<size_t>(i * count + j);
          clear = seen[ij] >= floor(i) || !checked[ij];
        }
        if (clear) return i;
      }
      return -1L;
    };
    const long in_sight = last_in_sight([&](long) { return min_clearance; });
    if (in_sight >= 0 && distance[in_sight] >= kMinCarrotDistance) {
      choice = in_sight;
    } else {
      // As much clearance as the path keeps up to each candidate
      // (np.minimum.accumulate of the clearance at the candidates).
      std::vector<double> along_path(arc.size());
      for (long i = 0; i < n; ++i) {
        const double here = map->sample(c_x[i], c_y[i]);
        along_path[i] = i == 0 ? here : np_minimum(along_path[i - 1], here);
      }
      const long relaxed = last_in_sight([&](long i) { return along_path[i] - 1e-9; });
      choice = relaxed >= 0 ? relaxed : 0;
    }
  }
  CarrotResult result;
  result.x = c_x[choice];
  result.y = c_y[choice];
  result.remaining = end - s_here;
  result.index = k;
  // The direction over the next stretch (Polyline.point_at, Python floats).
  const double s_ahead = py_min(arc[choice] + lookahead, end);
  const long m = segment_at(line, s_ahead);
  const double u = py_min(py_max((s_ahead - line.along[m]) / line.safe[m], 0.0), 1.0);
  result.ahead_x = (line.start[2 * m] + u * line.segment[2 * m]) - result.x;
  result.ahead_y = (line.start[2 * m + 1] + u * line.segment[2 * m + 1]) - result.y;
  result.segment = on[choice];
  return result;
}

}  // namespace fpm
