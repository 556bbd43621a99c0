// fpm_drake/fpm/planner/evidence.py: update_evidence without movers, operation
// for operation (with GridSpec.flat_cells_xy, GridMap::cell, and numpy's arange).
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "constants.hpp"
#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

void update_evidence(const GridMap& g, const EvidenceScan& s, int16_t* evidence) {
  const size_t n = s.beams;
  const double step = g.resolution;
  // np.arange(0.5·step, max_range, step): the first two values, then
  // start + i·(second − start) (numpy's fill).
  const double start = 0.5 * step;
  const size_t count = static_cast<size_t>(np_arange_count(start, s.max_range, step));
  std::vector<double> samples(count);
  if (count > 0) samples[0] = start;
  if (count > 1) samples[1] = start + step;
  const double delta = count > 1 ? samples[1] - start : 0.0;
  for (size_t i = 2; i < count; ++i) samples[i] = start + static_cast<double>(i) * delta;

  const size_t cells = static_cast<size_t>(g.rows) * static_cast<size_t>(g.columns);
  // 1: hit this scan; 2: lost MISS this scan; 4: gained HIT this scan.
  std::vector<uint8_t> mark(cells, 0);
  std::vector<long long> free_cells, hit_cells;
  for (size_t b = 0; b < n; ++b) {
    const double r = s.ranges[b];
    const bool valid = std::isfinite(r) && r >= 0.0;
    if (!valid) continue;
    const double range = r < s.max_range ? r : s.max_range;  // np.minimum, r finite
    const double angle = s.theta + s.directions[b];
    const double u_x = std::cos(angle), u_y = std::sin(angle);
    const double end = range - step;
    for (size_t i = 0; i < count && samples[i] < end; ++i) {
      const long long c = g.cell(s.x + u_x * samples[i], s.y + u_y * samples[i]);
      if (c >= 0) free_cells.push_back(c);
    }
    if (range < s.max_range - 0.5 * step && !(s.movable != nullptr && s.movable[b])) {
      const long long c = g.cell(s.x + u_x * range, s.y + u_y * range);
      if (c >= 0) {
        hit_cells.push_back(c);
        mark[c] |= 1;
      }
    }
  }
  // A cell indexed twice changes once, as numpy's a[index] -= 1 does.
  for (const long long c : free_cells) {
    if (mark[c] & 3) continue;  // hit, or done
    mark[c] |= 2;
    evidence[c] = static_cast<int16_t>(evidence[c] - kEvidenceMiss);
  }
  for (const long long c : hit_cells) {
    if (mark[c] & 4) continue;
    mark[c] |= 4;
    evidence[c] = static_cast<int16_t>(evidence[c] + kEvidenceHit);
  }
  // Within ±LIMIT, the cells that changed.
  for (const std::vector<long long>* changed : {&free_cells, &hit_cells})
    for (const long long c : *changed) {
      if (!(mark[c] & 6)) continue;
      if (evidence[c] < -kEvidenceLimit) evidence[c] = -kEvidenceLimit;
      if (evidence[c] > kEvidenceLimit) evidence[c] = kEvidenceLimit;
    }
}

}  // namespace fpm
