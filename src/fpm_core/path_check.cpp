// fpm_drake/fpm/guidance_step.py: the check of the path ahead (first_blocked,
// with _ahead, Polyline.nearest and GridSpec.cells).
#include <cmath>

#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

bool first_blocked(const Polyline& line, const double* points, const GridMap& map, double x,
                   double y, double min_clearance, double check_distance, double* blocked) {
  // _ahead: the points after the nearest segment's start (the last point
  // if none), within check_distance along them when there are several.
  const long n = static_cast<long>(line.segments) + 1;
  long k = 0;  // Polyline.nearest of a single point
  double t;
  if (line.segments > 0) nearest_on(line, x, y, &k, &t);
  long first = k + 1, count = n - k - 1;
  if (count == 0) first = n - 1, count = 1;
  double along = 0.0, previous_x = x, previous_y = y;
  for (long i = first; i < first + count; ++i) {
    const double p_x = points[2 * i], p_y = points[2 * i + 1];
    along += std::hypot(p_x - previous_x, p_y - previous_y);  // np.cumsum, in order
    previous_x = p_x, previous_y = p_y;
    if (count > 1 && !(along <= check_distance)) continue;
    // The cells inside the grid (outside, the map reads +inf: not blocked).
    if (map.sample(p_x, p_y) < min_clearance) {
      blocked[0] = p_x, blocked[1] = p_y;
      return true;
    }
  }
  return false;
}

}  // namespace fpm
