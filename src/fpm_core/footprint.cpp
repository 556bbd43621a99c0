// fpm_drake/fpm/se2/validity.py: the map clearance of a footprint at poses
// (centred_pose_clearance, with state_space.cos_sin, axis_cells, rotated
// and _read).
#include <cmath>

#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

// state_space.axis_cells of one coordinate ``u`` (centred cell units) along
// an axis of ``count`` cells: the two nearest cell indices.
void axis_cells(double u, long count, long long* low, long long* high) {
  const double half = 0.5 * static_cast<double>(count - 1);
  double lo, hi;
  if (count % 2) {  // cell centres at integers
    lo = std::ceil(u - 0.5);
    hi = std::floor(u + 0.5);
  } else {  // at half-integers
    const double a = std::floor(u) + 0.5, b = std::ceil(u) - 0.5;
    lo = np_minimum(a, b);
    hi = np_maximum(a, b);
  }
  *low = np_as_int64(lo + half);
  *high = np_as_int64(hi + half);
}

// _read: the clearance of cell (r, k), 0 outside the grid.
double cell_clearance(const double* clearance, long rows, long columns, long long r,
                      long long k) {
  return (r >= 0 && r < rows && k >= 0 && k < columns) ? clearance[r * columns + k] : 0.0;
}

// state_space.cos_sin of one angle: exactly even and odd, 0 exact at
// multiples of π/2.
void cos_sin(double angle, double* c, double* s) {
  const double magnitude = std::fabs(angle);
  *c = std::cos(magnitude);
  *s = std::sin(magnitude);
  if (angle < 0.0) *s = -*s;
  if (std::fabs(*c) < 1e-12) *c = 0.0;
  if (std::fabs(*s) < 1e-12) *s = 0.0;
}

}  // namespace

void centred_pose_clearance(const double* clearance, long rows, long columns,
                            const double* poses, long n, const double* core, long m,
                            double radius, double resolution, double* least) {
  for (long i = 0; i < n; ++i) {
    double c, s;
    cos_sin(poses[3 * i + 2], &c, &s);
    double smallest = 0.0;
    for (long j = 0; j < m; ++j) {
      const double x = core[2 * j], y = core[2 * j + 1];
      // rotated(core, cos, sin) / resolution, then put at the position.
      const double u_x = poses[3 * i] + (x * c - y * s) / resolution;
      const double u_y = poses[3 * i + 1] + (x * s + y * c) / resolution;
      long long r0, r1, k0, k1;
      axis_cells(u_y, rows, &r0, &r1);
      axis_cells(u_x, columns, &k0, &k1);
      double value = cell_clearance(clearance, rows, columns, r0, k0);
      if (r0 != r1 || k0 != k1) {  // half way: the other nearest cells, in the reference's order
        value = np_minimum(value, cell_clearance(clearance, rows, columns, r0, k1));
        value = np_minimum(value, cell_clearance(clearance, rows, columns, r1, k0));
        value = np_minimum(value, cell_clearance(clearance, rows, columns, r1, k1));
      }
      smallest = j == 0 ? value : np_minimum(smallest, value);
    }
    least[i] = smallest - radius;
  }
}

}  // namespace fpm
