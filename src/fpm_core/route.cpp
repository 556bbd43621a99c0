// fpm_drake/fpm/se2/route.py: the 2-D route's cost to go (grid Dijkstra).
#include <cmath>
#include <functional>
#include <queue>
#include <utility>
#include <vector>

#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

void grid_cost_to_go(const double* cost, long rows, long columns, const long* steps,
                     const double* half_lengths, int num_steps, const long long* sources,
                     size_t num_sources, double* distance) {
  // The reference builds an edge a -> b for every pair of 8-neighbours of
  // finite cost, weighted half_length * (cost[a] + cost[b]), and runs
  // SciPy's Dijkstra from every source at once (min_only). With positive
  // weights Dijkstra's distances are the one fixed point of
  // d[b] = min(d[b], d[a] + w(a, b)), whatever the order it visits nodes
  // in: a binary heap gives SciPy's Fibonacci heap's values bit for bit.
  const size_t cells = static_cast<size_t>(rows) * static_cast<size_t>(columns);
  for (size_t c = 0; c < cells; ++c) distance[c] = kInf;
  using Entry = std::pair<double, long>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (size_t s = 0; s < num_sources; ++s) {
    const long long c = sources[s];
    if (c < 0 || static_cast<size_t>(c) >= cells || !std::isfinite(cost[c])) continue;
    distance[c] = 0.0;
    queue.emplace(0.0, static_cast<long>(c));
  }
  while (!queue.empty()) {
    const auto [d, a] = queue.top();
    queue.pop();
    if (d > distance[a]) continue;
    const long i = a / columns, j = a % columns;
    const double here = cost[a];
    for (int m = 0; m < num_steps; ++m) {
      const long ii = i + steps[2 * m], jj = j + steps[2 * m + 1];
      if (ii < 0 || ii >= rows || jj < 0 || jj >= columns) continue;
      const long b = ii * columns + jj;
      if (!std::isfinite(cost[b])) continue;
      const double candidate = d + half_lengths[m] * (here + cost[b]);
      if (candidate < distance[b]) {
        distance[b] = candidate;
        queue.emplace(candidate, b);
      }
    }
  }
}

}  // namespace fpm
