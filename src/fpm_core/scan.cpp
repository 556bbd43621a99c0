// planar_scene.py: range_scan (the rays against circles and oriented
// rectangles; windowed here and in numpy alike, and both give the nearest
// distances of casting every beam, bit for bit) and detect_obstacles.
#include <cmath>
#include <limits>
#include <vector>

#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

// _slab_distance for one ray and one rectangle of its frame.
double slab_distance(double o_x, double o_y, double b_x, double b_y, double h_x, double h_y) {
  const double inv_x = 1.0 / b_x, inv_y = 1.0 / b_y;
  const double tx1 = (-h_x - o_x) * inv_x, tx2 = (h_x - o_x) * inv_x;
  const double ty1 = (-h_y - o_y) * inv_y, ty2 = (h_y - o_y) * inv_y;
  const double t_near = np_maximum(np_fmin(tx1, tx2), np_fmin(ty1, ty2));
  const double t_far = np_minimum(np_fmax(tx1, tx2), np_fmax(ty1, ty2));
  const bool inside = std::fabs(o_x) <= h_x && std::fabs(o_y) <= h_y;
  const bool hit = t_near <= t_far && t_far >= 0.0;
  return inside ? 0.0 : (hit ? np_maximum(t_near, 0.0) : kInf);
}

// Far off along one axis: hypot(d_x, d_y) cannot be below ``reach`` (a
// margin of 1 % against its rounding), so the caller skips it.
bool far_off_axis(double d_x, double d_y, double reach) {
  return std::fabs(d_x) > 1.01 * reach + 1e-9 || std::fabs(d_y) > 1.01 * reach + 1e-9;
}

}  // namespace

void range_scan(const Scene& scene, double x, double y, double theta, Values cos_R, Values sin_R,
                double max_range, double* ranges, bool* hit_box, bool* hit_movable) {
  const size_t n = cos_R.size;
  const double c = std::cos(theta), s = std::sin(theta);
  std::vector<double> u_x(n), u_y(n);
  for (size_t k = 0; k < n; ++k) {
    u_x[k] = c * cos_R[k] - s * sin_R[k];
    u_y[k] = s * cos_R[k] + c * sin_R[k];
  }
  // Circles that can be hit within the range: the nearest along each beam.
  // Only the beams that can reach a circle are cast against it (its angular
  // extent, asin(r/d), and three beams more): every other beam misses it
  // (infinite distance), which leaves its nearest distance as it is.
  std::vector<double> to_circles(n, kInf);
  const double beams_per_radian = static_cast<double>(n) / kTwoPi;
  for (size_t j = 0; j < scene.num_circles; ++j) {
    const double* circle = scene.circles + 3 * j;
    const double c_x = circle[0] - x, c_y = circle[1] - y;
    const double reach = max_range + circle[2];
    if (far_off_axis(c_x, c_y, reach)) continue;
    if (!(std::hypot(c_x, c_y) < reach)) continue;
    const double c_j = c_x * c_x + c_y * c_y - circle[2] * circle[2];
    long first = 0, count = static_cast<long>(n);
    const double ratio = circle[2] / std::sqrt(c_x * c_x + c_y * c_y);
    if (c_j > 0.0 && ratio < 0.999) {
      const long half = static_cast<long>(std::ceil(std::asin(ratio) * beams_per_radian)) + 3;
      if (2 * half + 1 < count) {
        // The beam nearest the centre's bearing, ψ_k = (2k − N)π/N, in the
        // robot frame the beams are turned by (c, s): in (−π, π] whatever θ.
        const double bearing = std::atan2(-s * c_x + c * c_y, c * c_x + s * c_y);
        const long centre = static_cast<long>(std::floor((bearing + kPi) * beams_per_radian + 0.5));
        first = centre - half, count = 2 * half + 1;
      }
    }
    for (long i = 0; i < count; ++i) {
      const size_t k = static_cast<size_t>(floor_mod(static_cast<double>(first + i),
                                                     static_cast<long>(n)));
      double distance;
      if (c_j <= 0.0) {
        distance = 0.0;  // the origin in (or on) the circle
      } else {
        const double b = c_x * u_x[k] + c_y * u_y[k];
        const double disc = b * b - c_j;
        const double t = b - std::sqrt(np_maximum(disc, 0.0));
        distance = (disc >= 0.0 && t >= 0.0) ? t : kInf;
      }
      to_circles[k] = np_minimum(to_circles[k], distance);
    }
  }
  // Rectangles in range: the nearest along each beam, and the first of them
  // at that distance (np.argmin's choice; 0 for a miss).
  std::vector<double> to_boxes(n, kInf);
  std::vector<long> nearest(n, -1);  // -1: no rectangle in range
  for (size_t j = 0; j < scene.num_boxes; ++j) {
    const double* box = scene.boxes + 5 * j;
    if (!(std::hypot(box[0] - x, box[1] - y) < max_range + std::hypot(box[3], box[4])))
      continue;
    const double cb = std::cos(box[2]), sb = std::sin(box[2]);
    const double d_x = x - box[0], d_y = y - box[1];
    const double o_x = cb * d_x + sb * d_y, o_y = cb * d_y - sb * d_x;
    for (size_t k = 0; k < n; ++k) {
      const double b_x = cb * u_x[k] + sb * u_y[k];
      const double b_y = cb * u_y[k] - sb * u_x[k];
      const double distance = slab_distance(o_x, o_y, b_x, b_y, box[3], box[4]);
      if (nearest[k] < 0 || distance < to_boxes[k]) {
        to_boxes[k] = distance;
        nearest[k] = static_cast<long>(j);
      }
    }
  }
  for (size_t k = 0; k < n; ++k) {
    ranges[k] = np_minimum(np_minimum(to_circles[k], to_boxes[k]), max_range);
    hit_box[k] = to_boxes[k] <= to_circles[k] && to_boxes[k] < max_range;
    hit_movable[k] = hit_box[k] && nearest[k] >= 0 && scene.movable[nearest[k]];
  }
}

size_t detect_obstacles(const double* circles, size_t num_circles, double x, double y,
                        double theta, double sensing_range, Values ranges, const bool* hit_box,
                        Values cos_R, Values sin_R, std::vector<double>* p_RQ,
                        std::vector<double>* radii) {
  const double c = std::cos(theta), s = std::sin(theta);
  size_t in_range = 0;
  p_RQ->clear();
  radii->clear();
  for (size_t j = 0; j < num_circles; ++j) {
    const double d_x = circles[3 * j] - x, d_y = circles[3 * j + 1] - y;
    if (far_off_axis(d_x, d_y, sensing_range)) continue;
    const double p_x = c * d_x + s * d_y, p_y = -s * d_x + c * d_y;
    if (std::hypot(p_x, p_y) < sensing_range) {
      p_RQ->push_back(p_x);
      p_RQ->push_back(p_y);
      radii->push_back(circles[3 * j + 2]);
      ++in_range;
    }
  }
  for (size_t k = 0; k < ranges.size; ++k) {
    if (!hit_box[k]) continue;
    p_RQ->push_back(ranges[k] * cos_R[k]);
    p_RQ->push_back(ranges[k] * sin_R[k]);
    radii->push_back(0.0);
  }
  return in_range;
}

}  // namespace fpm
