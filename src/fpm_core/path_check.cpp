// fpm_drake/fpm/guidance_step.py: the checks of the path ahead (first_blocked,
// with _ahead, Polyline.nearest and GridSpec.cells; poses_blocked, with
// se2.validity.pose_clearance).
#include <cmath>
#include <vector>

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

bool poses_blocked(const double* along, long n, const double* X_WR, const double* planned,
                   double kept, double progress, double check_distance, const double* clearance,
                   long rows, long columns, double origin_x, double origin_y, double resolution,
                   const double* core, long m, double radius) {
  // From the first pose at the robot's place (a turn in place there too).
  long first = np_search_right(along, n, progress) - 1;
  if (first < 0) first = 0;
  first = np_search_left(along, n, along[first]);
  const long last = np_search_right(along, n, progress + check_distance);
  const long end = std::min(std::max(last, first + 1), n);
  // The poses that kept the path's clearance when it was planned, in
  // centred cell units (se2.state_space.centred, grid_centre).
  const double c_x = origin_x + 0.5 * static_cast<double>(columns - 1) * resolution;
  const double c_y = origin_y + 0.5 * static_cast<double>(rows - 1) * resolution;
  std::vector<double> poses_U;
  std::vector<double> kept_planned;
  for (long i = first; i < end; ++i) {
    if (!(planned[i] >= kept)) continue;
    poses_U.push_back((X_WR[3 * i] - c_x) / resolution);
    poses_U.push_back((X_WR[3 * i + 1] - c_y) / resolution);
    poses_U.push_back(X_WR[3 * i + 2]);
    kept_planned.push_back(planned[i]);
  }
  const long count = static_cast<long>(kept_planned.size());
  if (count == 0) return false;
  std::vector<double> now(static_cast<size_t>(count));
  centred_pose_clearance(clearance, rows, columns, poses_U.data(), count, core, m, radius,
                         resolution, now.data());
  const double slack = 0.5 * resolution;
  for (long j = 0; j < count; ++j)
    if (now[j] < kept - slack && now[j] < kept_planned[j] - slack) return true;
  return false;
}

}  // namespace fpm
