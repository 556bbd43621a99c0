// fpm_drake/fpm/guidance_step.py: the check of the path ahead (first_blocked,
// with _ahead, Polyline.nearest and GridSpec.cells).
#include <cmath>
#include <vector>

#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

// Polyline.nearest: the segment holding the path point nearest (x, y).
long nearest_segment(const double* start, const double* segment, const double* safe,
                     long segments, double x, double y) {
  if (segments == 0) return 0;
  std::vector<double> gap(static_cast<size_t>(segments));
  for (long k = 0; k < segments; ++k) {
    const double a_x = start[2 * k], a_y = start[2 * k + 1];
    const double s_x = segment[2 * k], s_y = segment[2 * k + 1];
    const double t = np_minimum(
        np_maximum(((x - a_x) * s_x + (y - a_y) * s_y) / (safe[k] * safe[k]), 0.0), 1.0);
    gap[k] = std::hypot(a_x + t * s_x - x, a_y + t * s_y - y);
  }
  return np_argmin(gap.data(), segments);
}

}  // namespace

bool first_blocked(const double* points, long n, const double* start, const double* segment,
                   const double* safe, const double* clearance, long rows, long columns,
                   double origin_x, double origin_y, double resolution, double x, double y,
                   double min_clearance, double check_distance, double* blocked) {
  // _ahead: the points after the nearest segment's start (the last point
  // if none), within check_distance along them when there are several.
  const long k = nearest_segment(start, segment, safe, n - 1, x, y);
  long first = k + 1, count = n - k - 1;
  if (count == 0) first = n - 1, count = 1;
  double along = 0.0, previous_x = x, previous_y = y;
  for (long i = first; i < first + count; ++i) {
    const double p_x = points[2 * i], p_y = points[2 * i + 1];
    along += std::hypot(p_x - previous_x, p_y - previous_y);  // np.cumsum, in order
    previous_x = p_x, previous_y = p_y;
    if (count > 1 && !(along <= check_distance)) continue;
    // GridSpec.cells: the nearest cell, if inside the grid.
    const long long r = np_as_int64(std::nearbyint((p_y - origin_y) / resolution));
    const long long c = np_as_int64(std::nearbyint((p_x - origin_x) / resolution));
    if (!(r >= 0 && r < rows && c >= 0 && c < columns)) continue;
    if (clearance[r * columns + c] < min_clearance) {
      blocked[0] = p_x, blocked[1] = p_y;
      return true;
    }
  }
  return false;
}

}  // namespace fpm
