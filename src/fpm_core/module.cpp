// fpm_drake.fpm._core: the kernels of kernels.hpp for Python (pybind11).
//
// Each function takes the numbers its numpy reference reads, flattened, and
// returns what the reference computes (fpm_drake/fpm/_compiled.py makes the
// reference's objects from it), or NotImplemented where its inputs leave the
// kernel's domain (non-finite obstacles, mismatched sizes): the caller then
// runs the numpy reference, which gives the reference's answer or error.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <tuple>
#include <vector>

#include "constants.hpp"
#include "kernels.hpp"
#include "numpy_like.hpp"

namespace py = pybind11;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using CapsuleTuple = std::tuple<double, double, double>;

fpm::Capsule capsule_of(const CapsuleTuple& c) {
  return fpm::Capsule{std::get<0>(c), std::get<1>(c), std::get<2>(c)};
}

fpm::Values values_of(const Array& a) {
  return fpm::Values{a.data(), static_cast<size_t>(a.size())};
}

py::object not_implemented() { return py::reinterpret_borrow<py::object>(Py_NotImplemented); }

// Obstacles as the reference reshapes them ((-1, 2) and (-1,)), if they are
// that and finite.
bool obstacles_of(const Array& p_RQ, const Array& radii, bool require_finite,
                  fpm::Obstacles* obstacles) {
  const size_t size = static_cast<size_t>(p_RQ.size());
  if (size % 2 != 0 || static_cast<size_t>(radii.size()) != size / 2) return false;
  *obstacles = fpm::Obstacles{p_RQ.data(), radii.data(), size / 2};
  if (require_finite &&
      !(fpm::all_finite(p_RQ.data(), size) && fpm::all_finite(radii.data(), size / 2)))
    return false;
  return true;
}

bool grid_size_ok(long n) { return n >= fpm::kMinDirections && n <= fpm::kMaxDirections; }

py::object translational_decision(long n, const CapsuleTuple& capsule, const Array& p_RQ,
                                  const Array& radii, double g_x, double g_y,
                                  double goal_distance, double travel, double previous,
                                  bool with_narrow, double safety_distance, double sensing_range,
                                  double epsilon, double eta, double v_max, double v_min,
                                  double hysteresis, double approach_radius, double recede_speed,
                                  double goal_snap_radius, double approach_deceleration,
                                  double control_period) {
  fpm::Obstacles obstacles{};
  if (!grid_size_ok(n) || !obstacles_of(p_RQ, radii, true, &obstacles) || !std::isfinite(g_x) ||
      !std::isfinite(g_y) || std::isnan(travel))
    return not_implemented();
  const fpm::TranslationalParams t{safety_distance, sensing_range, epsilon,        eta,
                                   v_max,           v_min,         hysteresis,     approach_radius,
                                   recede_speed,    goal_snap_radius, approach_deceleration,
                                   control_period};
  py::array_t<double> mu_goal(n), mu_obstacle(n), mu_mix(n);
  py::object narrow = py::none();
  double* narrow_data = nullptr;
  if (with_narrow) {
    py::array_t<double> mu_narrow(n);
    narrow_data = mu_narrow.mutable_data();
    narrow = std::move(mu_narrow);
  }
  const fpm::TranslationalResult r = fpm::translational_decision(
      n, capsule_of(capsule), obstacles, g_x, g_y, goal_distance, travel, previous, t,
      mu_goal.mutable_data(), mu_obstacle.mutable_data(), mu_mix.mutable_data(), narrow_data);
  return py::make_tuple(r.phi_out, r.v_out, r.index, mu_goal, mu_obstacle, mu_mix, narrow);
}

py::object obstacle_pmfs(long n, const std::vector<CapsuleTuple>& capsules, const Array& p_RQ,
                         const Array& radii, double safety_distance, double sensing_range,
                         double travel) {
  fpm::Obstacles obstacles{};
  if (n < 1 || capsules.empty() || !obstacles_of(p_RQ, radii, true, &obstacles) ||
      std::isnan(travel))
    return not_implemented();
  std::vector<fpm::Capsule> shapes;
  for (const auto& c : capsules) shapes.push_back(capsule_of(c));
  py::array_t<double> out({static_cast<py::ssize_t>(shapes.size()), static_cast<py::ssize_t>(n)});
  double* data = out.mutable_data();
  fpm::obstacle_pmfs(n, shapes, obstacles, safety_distance, sensing_range, travel, data);
  return out;
}

py::object swept_clearance(const CapsuleTuple& capsule, const Array& p_RQ, const Array& radii,
                           const Array& headings, double direction, double travel,
                           double exact_below) {
  fpm::Obstacles obstacles{};
  if (!obstacles_of(p_RQ, radii, true, &obstacles) || !std::isfinite(direction) ||
      std::isnan(travel) || std::isnan(exact_below))
    return not_implemented();
  py::array_t<double> out(static_cast<py::ssize_t>(headings.size()));
  double* data = out.mutable_data();
  fpm::swept_clearance(capsule_of(capsule), obstacles, values_of(headings), direction, travel,
                       exact_below, data);
  return out;
}

py::object align(long n, const CapsuleTuple& capsule, const Array& p_RQ, const Array& radii,
                 double g_x, double g_y, double goal_distance, double usual_heading,
                 double current_best, bool aligning, long side, double narrow_direction,
                 double travelled, const py::object& mu_goal, const py::object& mu_narrow,
                 double safety_distance, double sensing_range, double epsilon, double eta,
                 double enter_gain, double margin, double exit_margin, double slack,
                 double min_travel, double horizon, long num_headings) {
  fpm::Obstacles obstacles{};
  if (!grid_size_ok(n) || !obstacles_of(p_RQ, radii, false, &obstacles) || !std::isfinite(g_x) ||
      !std::isfinite(g_y) || !std::isfinite(usual_heading) || num_headings > fpm::kMaxDirections)
    return not_implemented();
  // The obstacles the reference keeps (within the sensing range) must be finite.
  for (size_t j = 0; j < obstacles.count; ++j)
    if (std::hypot(obstacles.x(j), obstacles.y(j)) < sensing_range &&
        !std::isfinite(obstacles.radii[j]))
      return not_implemented();
  Array goal, narrow;
  const double* goal_data = nullptr;
  const double* narrow_data = nullptr;
  if (!mu_goal.is_none()) {
    goal = Array::ensure(mu_goal);
    if (!goal || goal.size() != n) return not_implemented();
    goal_data = goal.data();
  }
  if (!mu_narrow.is_none()) {
    narrow = Array::ensure(mu_narrow);
    if (!narrow || narrow.size() != n) return not_implemented();
    narrow_data = narrow.data();
  }
  const fpm::PassageParams p{safety_distance, sensing_range, epsilon, eta,     enter_gain,  margin,
                             exit_margin,     slack,         min_travel, horizon, num_headings};
  const fpm::AlignmentInput state{aligning, side, narrow_direction, travelled};
  fpm::AlignmentResult r;
  r = fpm::align(n, capsule_of(capsule), obstacles, g_x, g_y, goal_distance, usual_heading,
                 current_best, state, goal_data, narrow_data, p);
  py::object target = r.has_target ? py::object(py::float_(r.target)) : py::object(py::none());
  return py::make_tuple(target, r.aligning, r.side, r.keeps_travelled, r.narrow_direction, r.grade,
                        r.clearance_now);
}

py::object rotational_decision(long n, const Array& ranges, const Array& contour, double g_x,
                               double g_y, double goal_distance, double goal_heading,
                               double previous_target, bool has_aligned, double aligned_heading,
                               double turning, double sensing_range, double alpha, double epsilon,
                               double eta, bool enabled, bool front_back_symmetric,
                               double window_half_width, double omega_max, double omega_min,
                               double omega_gain, double heading_deadband, double hysteresis,
                               double goal_heading_radius, double goal_snap_radius,
                               double control_period) {
  if (!grid_size_ok(n) || ranges.size() != n || contour.size() != n || !std::isfinite(g_x) ||
      !std::isfinite(g_y) || !std::isfinite(goal_heading) ||
      (has_aligned && !std::isfinite(aligned_heading)) || !std::isfinite(window_half_width) ||
      window_half_width < 0.0)
    return not_implemented();
  const fpm::RotationalParams r{sensing_range,       alpha,          epsilon,         eta,
                                enabled,             front_back_symmetric,
                                window_half_width,   omega_max,      omega_min,       omega_gain,
                                heading_deadband,    hysteresis,     goal_heading_radius,
                                goal_snap_radius,    control_period};
  py::array_t<double> mu_goal(n), mu_obstacle(n), mu_mix(n), h(n);
  const fpm::RotationalResult result = fpm::rotational_decision(
      n, values_of(ranges), contour.data(), g_x, g_y, goal_distance, goal_heading,
      previous_target, has_aligned, aligned_heading, turning, r, mu_goal.mutable_data(),
      mu_obstacle.mutable_data(), mu_mix.mutable_data(), h.mutable_data());
  return py::make_tuple(result.phi_ori, result.omega, result.index, result.heading, mu_goal,
                        mu_obstacle, mu_mix, h);
}

py::object sector_clearance(const Array& ranges, const Array& contour, double direction,
                            double half_width) {
  if (ranges.size() < 1 || contour.size() != ranges.size() || !std::isfinite(direction) ||
      !std::isfinite(half_width))
    return not_implemented();
  double clearance = 0.0;
  if (!fpm::sector_clearance(values_of(ranges), contour.data(), direction, half_width, &clearance))
    return py::none();
  return py::float_(clearance);
}

py::object scan_returns(const CapsuleTuple& capsule, const Array& ranges, const Array& units) {
  if (units.size() != 2 * ranges.size()) return not_implemented();
  fpm::ScanReturns r;
  r = fpm::scan_returns(capsule_of(capsule), values_of(ranges), units.data());
  const py::ssize_t count = static_cast<py::ssize_t>(r.points.size() / 2);
  py::array_t<double> points({count, static_cast<py::ssize_t>(2)});
  if (count) std::memcpy(points.mutable_data(), r.points.data(), r.points.size() * sizeof(double));
  return py::make_tuple(points, r.clearance, r.seeing);
}

py::object motion_allowed(const CapsuleTuple& capsule, const Array& points, double now,
                          long num_ranges, double rotation, double t_x, double t_y,
                          double stop_clearance) {
  // As many samples as the reference takes: refuse what it could not hold either.
  if (points.size() % 2 != 0 || !fpm::motion_samples_fit(num_ranges, rotation, t_x, t_y) ||
      !fpm::all_finite(points.data(), points.size()))
    return not_implemented();
  bool allowed;
  allowed = fpm::motion_allowed(capsule_of(capsule), points.data(),
                                static_cast<size_t>(points.size() / 2), now, num_ranges,
                                rotation, t_x, t_y, stop_clearance);
  return py::bool_(allowed);
}

// The carrot's candidates and the samples of each line of sight: more than
// this many, the reference runs (it would need that much memory too).
constexpr double kMaxSamples = 1e6;

py::object carrot(const Array& start, const Array& segment, const Array& length,
                  const Array& safe, const Array& along, double p_x, double p_y,
                  double lookahead, double step, const py::object& clearance, double origin_x,
                  double origin_y, double resolution, long rows, long columns,
                  double min_clearance) {
  const py::ssize_t segments = length.size();
  if (segments < 1 || start.size() != 2 * segments || segment.size() != 2 * segments ||
      safe.size() != segments || along.size() != segments + 1 || !std::isfinite(p_x) ||
      !std::isfinite(p_y) || !std::isfinite(lookahead) || !(step > 0.0) ||
      !(std::fabs(lookahead / step) <= kMaxSamples) ||
      !fpm::all_finite(start.data(), start.size()) ||
      !fpm::all_finite(segment.data(), segment.size()) ||
      !fpm::all_finite(length.data(), length.size()) ||
      !fpm::all_finite(safe.data(), safe.size()) || !fpm::all_finite(along.data(), along.size()))
    return not_implemented();
  Array values;
  fpm::GridMap map{origin_x, origin_y, resolution, rows, columns, nullptr};
  if (!clearance.is_none()) {
    values = Array::ensure(clearance);
    if (!values || values.ndim() != 2 || values.shape(0) != rows || values.shape(1) != columns ||
        !(resolution > 0.0) || !(std::fabs(lookahead / resolution) * std::fabs(lookahead / step)
                                 <= kMaxSamples) ||
        !std::isfinite(origin_x) || !std::isfinite(origin_y))
      return not_implemented();
    map.values = values.data();
  }
  const fpm::Polyline line{start.data(), segment.data(), length.data(), safe.data(),
                           values_of(along), static_cast<size_t>(segments)};
  const fpm::CarrotResult r = fpm::carrot(line, p_x, p_y, lookahead, step,
                                          map.values == nullptr ? nullptr : &map, min_clearance);
  return py::make_tuple(r.x, r.y, r.ahead_x, r.ahead_y, r.segment, r.remaining, r.index);
}

using Integers = py::array_t<long long, py::array::c_style | py::array::forcecast>;
using Flags = py::array_t<bool, py::array::c_style | py::array::forcecast>;

template <typename T>
py::array_t<T> array_of(const std::vector<T>& values, py::ssize_t columns = 1) {
  const py::ssize_t rows = static_cast<py::ssize_t>(values.size()) / columns;
  py::array_t<T> out = columns == 1 ? py::array_t<T>(rows) : py::array_t<T>({rows, columns});
  if (!values.empty()) std::memcpy(out.mutable_data(), values.data(), values.size() * sizeof(T));
  return out;
}

py::object update_tracks(const Integers& ids, const Array& position, const Array& velocity,
                         const Array& radius, const Array& last_seen, const Integers& hits,
                         const Flags& agent, long long next_id, double stamp,
                         const Array& centres, const Array& radii, const Flags& detected_agent,
                         double t, double gate, double max_speed, double alpha, double beta,
                         double forget_after) {
  const py::ssize_t n = ids.size(), m = radii.size();
  if (position.size() != 2 * n || velocity.size() != 2 * n || radius.size() != n ||
      last_seen.size() != n || hits.size() != n || agent.size() != n ||
      centres.size() != 2 * m || detected_agent.size() != m)
    return not_implemented();
  const fpm::TrackTable tracks{ids.data(),       position.data(), velocity.data(),
                               radius.data(),    last_seen.data(), hits.data(),
                               agent.data(),     static_cast<size_t>(n), next_id, stamp};
  const fpm::TrackerParams params{gate, max_speed, alpha, beta, forget_after};
  const fpm::TrackUpdate r = fpm::update_tracks(tracks, centres.data(), radii.data(),
                                                detected_agent.data(), static_cast<size_t>(m), t,
                                                params);
  py::array_t<bool> is_agent(static_cast<py::ssize_t>(r.agent.size()));
  bool* flags = is_agent.mutable_data();
  for (size_t i = 0; i < r.agent.size(); ++i) flags[i] = r.agent[i];
  return py::make_tuple(array_of(r.ids), array_of(r.position, 2), array_of(r.velocity, 2),
                        array_of(r.radius), array_of(r.last_seen), array_of(r.hits), r.next_id,
                        is_agent);
}


// Python's math.hypot, which is not the C library's (CPython sums the
// squares in extended precision): what the reference's glue calls.
PyObject* python_hypot_function = nullptr;

double python_hypot(double x, double y) {
  PyObject* a = PyFloat_FromDouble(x);
  PyObject* b = PyFloat_FromDouble(y);
  PyObject* r = PyObject_CallFunctionObjArgs(python_hypot_function, a, b, nullptr);
  Py_DECREF(a);
  Py_DECREF(b);
  if (r == nullptr) throw py::error_already_set();
  const double value = PyFloat_AsDouble(r);
  Py_DECREF(r);
  return value;
}

// The numbers of fpm::StepParams in the order _compiled.control_step lists them.
constexpr py::ssize_t kStepNumbers = 45;

// control_step: the next memory as one vector (ControllerMemory's fields in
// order, the PMFs last if kept), or NotImplemented where the reference must run.
py::object control_step(const Array& numbers, const Array& contour, const Array& units,
                        const Array& jacobian, double time, const Array& robot_state,
                        const Array& goal, const Array& p_RQ, const Array& radii,
                        const Array& ranges, double scan_stamp, double valid_fraction,
                        const Array& scan_pose, const Array& measured, bool has_planned_heading,
                        double planned_heading, const py::object& admissible,
                        bool has_planned_clearance, double planned_clearance,
                        const Array& translational_command, const Array& rotational_command,
                        const Array& alignment, long failed_wheel, long response,
                        const Array& suspect_counts, const Array& last_command,
                        const Array& command_before_last, const Array& last_measured,
                        const Array& last_sight, double stopped_steps, bool keep_pmfs) {
  if (numbers.size() != kStepNumbers) return not_implemented();
  const double* v = numbers.data();
  const long n = static_cast<long>(v[0]);
  const py::ssize_t wheels = jacobian.ndim() == 2 ? jacobian.shape(0) : 0;
  fpm::Obstacles obstacles{};
  if (!grid_size_ok(n) || contour.size() != n || units.size() != 2 * n || ranges.size() != n ||
      wheels < 1 || jacobian.shape(1) != 3 || robot_state.size() != 6 || goal.size() != 3 ||
      scan_pose.size() != 3 || measured.size() != wheels ||
      translational_command.size() != 5 || rotational_command.size() != 4 ||
      alignment.size() != 6 || suspect_counts.size() != wheels ||
      last_command.size() != wheels || command_before_last.size() != wheels ||
      last_measured.size() != wheels || last_sight.size() != 3 + n ||
      !obstacles_of(p_RQ, radii, true, &obstacles) ||
      !fpm::all_finite(robot_state.data(), 6) || !fpm::all_finite(goal.data(), 3) ||
      !std::isfinite(alignment.data()[1]) || failed_wheel < 0 || failed_wheel > wheels ||
      (response == fpm::kStopped && failed_wheel != 0) ||
      !std::isfinite(v[39]) ||                                   // sector_half_width
      !std::isfinite(v[29]) || v[29] < 0.0 ||                    // window_half_width
      v[25] > static_cast<double>(fpm::kMaxDirections))          // num_headings
    return not_implemented();
  // The heading plan's bins: HEADING_BINS of them, as the reference indexes.
  Array bins;
  const double* admissible_data = nullptr;
  if (has_planned_heading) {
    if (admissible.is_none()) return not_implemented();
    bins = Array::ensure(admissible);
    if (!bins || bins.ndim() != 1 || bins.size() != fpm::kHeadingBins) return not_implemented();
    admissible_data = bins.data();
  }
  // A side or wheel beyond what a long holds (the reference's int() is exact).
  if (!(std::fabs(alignment.data()[1]) < 4e18)) return not_implemented();
  const fpm::TranslationalParams t{v[4], v[5], v[6],  v[7],  v[8],  v[9],
                                   v[10], v[11], v[12], v[13], v[14], v[15]};
  const fpm::PassageParams passage{v[4],  v[5],  v[6],  v[7],  v[19], v[20],
                                   v[21], v[22], v[23], v[24], static_cast<long>(v[25])};
  const fpm::RotationalParams r{v[5],  v[26], v[6],  v[7],  v[27] != 0.0, v[28] != 0.0,
                                v[29], v[30], v[31], v[32], v[33],        v[34],
                                v[35], v[13], v[15]};
  const fpm::StepParams params{n,       fpm::Capsule{v[1], v[2], v[3]},
                               contour.data(), units.data(),
                               t,       v[16], v[17], v[18] != 0.0, passage, r,
                               v[36] != 0.0, v[37], v[38], v[39], v[40], v[41],
                               v[15],   v[42], v[43] != 0.0,
                               jacobian.data(), static_cast<size_t>(wheels), v[44],
                               &python_hypot};
  const fpm::StepObservation observation{time,
                                         robot_state.data(),
                                         goal.data(),
                                         obstacles,
                                         values_of(ranges),
                                         scan_stamp,
                                         valid_fraction,
                                         scan_pose.data(),
                                         measured.data(),
                                         has_planned_heading,
                                         planned_heading,
                                         admissible_data,
                                         has_planned_clearance,
                                         planned_clearance};
  const fpm::StepMemory memory{translational_command.data(), rotational_command.data(),
                               alignment.data(),             failed_wheel,
                               response,                     suspect_counts.data(),
                               last_command.data(),          command_before_last.data(),
                               last_measured.data(),         last_sight.data(),
                               stopped_steps};
  const py::ssize_t size = 29 + 5 * wheels + n;
  py::array_t<double> out(size + (keep_pmfs ? 7 * n : 0));
  double* data = out.mutable_data();
  if (!fpm::control_step(params, observation, memory, data, keep_pmfs ? data + size : nullptr))
    return not_implemented();
  return std::move(out);
}

// wheel_speeds: ``twist @ J.T`` in the kernel's order (for the order's check).
py::object wheel_speeds(const Array& jacobian, const Array& twist) {
  if (jacobian.ndim() != 2 || jacobian.shape(1) != 3 || twist.size() != 3)
    return not_implemented();
  const size_t n = static_cast<size_t>(jacobian.shape(0));
  py::array_t<double> speeds(static_cast<py::ssize_t>(n));
  fpm::wheel_speeds(jacobian.data(), n, twist.data(), speeds.mutable_data());
  return speeds;
}

// wheel_step: (twist, wheel speeds, scale, failed wheel, response, suspect
// counts), or NotImplemented for sizes that do not match, a failed wheel
// that is not one, or a roller move.
py::object wheel_step(const Array& jacobian, double max_wheel_speed, double control_period,
                      double motor_time_constant, double now, long failed_wheel, long response,
                      const Array& suspect_counts, const Array& last_measured,
                      const Array& last_command, const Array& command_before_last,
                      const Array& measured, const Array& twist, bool roller_move) {
  if (jacobian.ndim() != 2 || jacobian.shape(1) != 3 || jacobian.shape(0) < 1 ||
      twist.size() != 3)
    return not_implemented();
  const py::ssize_t n = jacobian.shape(0);
  if (suspect_counts.size() != n || last_measured.size() != n || last_command.size() != n ||
      command_before_last.size() != n || measured.size() != n || failed_wheel < 0 ||
      failed_wheel > n)
    return not_implemented();
  const fpm::WheelStepInputs in{jacobian.data(),     static_cast<size_t>(n),
                                max_wheel_speed,     control_period,
                                motor_time_constant, now,
                                failed_wheel,        response,
                                suspect_counts.data(), last_measured.data(),
                                last_command.data(), command_before_last.data(),
                                measured.data(),     twist.data(),
                                roller_move};
  py::array_t<double> twist_out(3), speeds(n), suspects(n);
  const fpm::WheelStepResult r = fpm::wheel_step(in, twist_out.mutable_data(),
                                                 speeds.mutable_data(), suspects.mutable_data());
  if (!r.valid) return not_implemented();
  return py::make_tuple(twist_out, speeds, r.scale, r.failed_wheel, r.response, suspects);
}

// tracking_force: the generalized force, or NotImplemented where an index
// falls outside the state or the force, or the sizes do not pair up (what the
// reference's indexing and zips would make of it). ``indices``: θ, v_x, the
// force's first, nv, then (velocity, state index) per wheel; ``numbers``:
// mass, inertia, τ, the force and torque limits, the wheel gain and radius.
py::object tracking_force(const Integers& indices, const Array& numbers, const Array& forward,
                          const Array& x, const Array& motors) {
  if (forward.ndim() != 2 || forward.shape(0) != 3 || x.ndim() != 1 || motors.ndim() != 1 ||
      numbers.size() != 7 || indices.size() < 4)
    return not_implemented();
  const py::ssize_t wheels = forward.shape(1);
  if (motors.size() != wheels || indices.size() != 4 + 2 * wheels) return not_implemented();
  const long long* at = indices.data();
  const long long states = x.size();
  const long long theta = at[0], velocity = at[1], force = at[2], nv = at[3];
  // (Compared so that no sum can overflow.)
  // (A force longer than the state is no plant's: the reference judges it.)
  if (theta < 0 || theta >= states || velocity < 0 || velocity > states - 3 || force < 0 ||
      nv < 3 || force > nv - 3 || nv > states)
    return not_implemented();
  if (std::isinf(x.data()[theta])) return not_implemented();  // math.cos raises
  std::vector<size_t> wheel_velocity(wheels), wheel_state(wheels);
  for (py::ssize_t i = 0; i < wheels; ++i) {
    const long long v = at[4 + 2 * i], in_state = at[5 + 2 * i];
    if (v < 0 || v >= nv || in_state < 0 || in_state >= states) return not_implemented();
    wheel_velocity[i] = static_cast<size_t>(v);
    wheel_state[i] = static_cast<size_t>(in_state);
  }
  const double* n = numbers.data();
  const fpm::TrackingLawView law{forward.data(),
                                 static_cast<size_t>(wheels),
                                 static_cast<size_t>(theta),
                                 static_cast<size_t>(velocity),
                                 static_cast<size_t>(force),
                                 static_cast<size_t>(nv),
                                 wheel_velocity.data(),
                                 wheel_state.data(),
                                 n[0], n[1], n[2], n[3], n[4], n[5], n[6]};
  py::array_t<double> generalized(static_cast<py::ssize_t>(nv));
  fpm::tracking_force(law, x.data(), motors.data(), &python_hypot, generalized.mutable_data());
  return generalized;
}

// update_evidence: the new evidence grid (int16, rows × columns), or
// NotImplemented for a pose, cell size or range that is not finite, a cell
// size that is not positive, or sizes that do not pair up.
py::object update_evidence(const py::array_t<int16_t, py::array::c_style | py::array::forcecast>& evidence,
                           double origin_x, double origin_y, double resolution, double x,
                           double y, double theta, const Array& ranges, const Array& directions,
                           double max_range, const Flags& movable, bool has_movable) {
  const py::ssize_t n = ranges.size();
  if (evidence.ndim() != 2 || ranges.ndim() != 1 || directions.ndim() != 1 ||
      directions.size() != n || (has_movable && (movable.ndim() != 1 || movable.size() != n)) ||
      !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(theta) ||
      !std::isfinite(origin_x) || !std::isfinite(origin_y) || !std::isfinite(max_range) ||
      !(resolution > 0.0) || !std::isfinite(resolution))
    return not_implemented();
  for (py::ssize_t i = 0; i < n; ++i)
    if (!std::isfinite(directions.data()[i])) return not_implemented();
  // At most kMaxSamples samples a beam (the reference's arrays are beams ×
  // samples; beyond this it may run out of memory, and the count overflows).
  if (!(fpm::np_arange_count(0.5 * resolution, max_range, resolution) <= kMaxSamples))
    return not_implemented();
  const size_t rows = static_cast<size_t>(evidence.shape(0));
  const size_t columns = static_cast<size_t>(evidence.shape(1));
  py::array_t<int16_t> out({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(columns)});
  std::memcpy(out.mutable_data(), evidence.data(), rows * columns * sizeof(int16_t));
  const fpm::GridMap grid{origin_x, origin_y, resolution, static_cast<long>(rows),
                          static_cast<long>(columns), nullptr};
  const fpm::EvidenceScan scan{x,         y, theta, ranges.data(), directions.data(),
                               has_movable ? movable.data() : nullptr, static_cast<size_t>(n),
                               max_range};
  fpm::update_evidence(grid, scan, out.mutable_data());
  return out;
}

// range_scan: (ranges, hit_box, hit_movable), or NotImplemented for a scene
// that is not finite or not shaped (n, 3), (m, 5), (m,).
py::object range_scan(const Array& circles, const Array& boxes, const Flags& movable, double x,
                      double y, double theta, const Array& cos_R, const Array& sin_R,
                      double max_range) {
  const size_t num_circles = static_cast<size_t>(circles.size()) / 3;
  const size_t num_boxes = static_cast<size_t>(boxes.size()) / 5;
  const size_t n = static_cast<size_t>(cos_R.size());
  if (circles.size() % 3 != 0 || boxes.size() % 5 != 0 ||
      static_cast<size_t>(movable.size()) != num_boxes ||
      static_cast<size_t>(sin_R.size()) != n || n == 0 ||
      !fpm::all_finite(circles.data(), circles.size()) ||
      !fpm::all_finite(boxes.data(), boxes.size()) || !std::isfinite(x) || !std::isfinite(y) ||
      !std::isfinite(theta) || std::isnan(max_range))
    return not_implemented();
  const fpm::Scene scene{circles.data(), num_circles, boxes.data(), num_boxes, movable.data()};
  py::array_t<double> ranges(n);
  py::array_t<bool> hit_box(n), hit_movable(n);
  fpm::range_scan(scene, x, y, theta, values_of(cos_R), values_of(sin_R), max_range,
                  ranges.mutable_data(), hit_box.mutable_data(), hit_movable.mutable_data());
  return py::make_tuple(ranges, hit_box, hit_movable);
}

// detect_obstacles: (p_RQ (k, 2), radii (k,), number of circles), or
// NotImplemented for circles not finite or sizes that do not match.
py::object detect_obstacles(const Array& circles, double x, double y, double theta,
                            double sensing_range, const Array& ranges, const Flags& hit_box,
                            const Array& cos_R, const Array& sin_R) {
  const size_t n = static_cast<size_t>(ranges.size());
  if (circles.size() % 3 != 0 || static_cast<size_t>(hit_box.size()) != n ||
      static_cast<size_t>(cos_R.size()) != n || static_cast<size_t>(sin_R.size()) != n ||
      !fpm::all_finite(circles.data(), circles.size()) || !std::isfinite(x) ||
      !std::isfinite(y) || !std::isfinite(theta))
    return not_implemented();
  std::vector<double> p_RQ, radii;
  const size_t in_range = fpm::detect_obstacles(
      circles.data(), static_cast<size_t>(circles.size()) / 3, x, y, theta, sensing_range,
      values_of(ranges), hit_box.data(), values_of(cos_R), values_of(sin_R), &p_RQ, &radii);
  py::array_t<double> points({static_cast<py::ssize_t>(radii.size()), py::ssize_t{2}});
  std::memcpy(points.mutable_data(), p_RQ.data(), p_RQ.size() * sizeof(double));
  py::array_t<double> radii_out(static_cast<py::ssize_t>(radii.size()));
  std::memcpy(radii_out.mutable_data(), radii.data(), radii.size() * sizeof(double));
  return py::make_tuple(points, radii_out, in_range);
}

py::object grid_cost_to_go(const Array& cost, const Integers& steps, const Array& half_lengths,
                           const Integers& sources) {
  // The domain: a 2-D grid whose finite costs are > 0 (positive weights),
  // steps (m, 2) with m half lengths > 0, sources on the grid.
  if (cost.ndim() != 2 || steps.ndim() != 2 || steps.shape(1) != 2 ||
      half_lengths.size() != steps.shape(0) || steps.shape(0) > 64)
    return not_implemented();
  const double* c = cost.data();
  for (py::ssize_t k = 0; k < cost.size(); ++k)
    if (std::isfinite(c[k]) && !(c[k] > 0.0)) return not_implemented();
  for (py::ssize_t m = 0; m < half_lengths.size(); ++m)
    if (!(half_lengths.data()[m] > 0.0) || !std::isfinite(half_lengths.data()[m]))
      return not_implemented();
  for (py::ssize_t k = 0; k < sources.size(); ++k)
    if (sources.data()[k] < 0 || sources.data()[k] >= cost.size()) return not_implemented();
  std::vector<long> step_values(static_cast<size_t>(steps.size()));
  for (py::ssize_t k = 0; k < steps.size(); ++k) step_values[k] = static_cast<long>(steps.data()[k]);
  py::array_t<double> distance(cost.size());
  fpm::grid_cost_to_go(c, static_cast<long>(cost.shape(0)), static_cast<long>(cost.shape(1)),
                       step_values.data(), half_lengths.data(),
                       static_cast<int>(half_lengths.size()), sources.data(),
                       static_cast<size_t>(sources.size()), distance.mutable_data());
  return std::move(distance);
}

py::object centred_pose_clearance(const Array& clearance, long rows, long columns,
                                  const Array& poses, const Array& core, double radius,
                                  double resolution) {
  // The domain: a grid of at least one cell that ``clearance`` fills, n
  // poses (n, 3), a core of at least one point (m, 2), a radius that is not
  // zero (which of two equal zeros numpy's min keeps is its own: less a
  // radius, both are the same number).
  const py::ssize_t n = poses.size() / 3, m = core.size() / 2;
  if (rows < 1 || columns < 1 || clearance.size() != rows * columns || poses.size() != 3 * n ||
      core.ndim() != 2 || core.shape(1) != 2 || m < 1 || radius == 0.0)
    return not_implemented();
  py::array_t<double> least(n);
  fpm::centred_pose_clearance(clearance.data(), rows, columns, poses.data(),
                              static_cast<long>(n), core.data(), static_cast<long>(m), radius,
                              resolution, least.mutable_data());
  return std::move(least);
}

// poses_blocked: bool, or NotImplemented outside the domain (no pose, sizes
// that do not match, a path or poses not finite, a zero radius).
py::object poses_blocked(const Array& along, const Array& X_WR, const Array& planned,
                         double kept, double progress, double check_distance,
                         const Array& clearance, long rows, long columns, double origin_x,
                         double origin_y, double resolution, const Array& core, double radius) {
  const py::ssize_t n = along.size(), m = core.size() / 2;
  if (n < 1 || X_WR.size() != 3 * n || planned.size() != n || rows < 1 || columns < 1 ||
      clearance.size() != rows * columns || core.ndim() != 2 || core.shape(1) != 2 || m < 1 ||
      radius == 0.0 || !fpm::all_finite(along.data(), n) ||
      !fpm::all_finite(X_WR.data(), X_WR.size()))
    return not_implemented();
  return py::bool_(fpm::poses_blocked(along.data(), static_cast<long>(n), X_WR.data(),
                                      planned.data(), kept, progress, check_distance,
                                      clearance.data(), rows, columns, origin_x, origin_y,
                                      resolution, core.data(), static_cast<long>(m), radius));
}

py::object first_blocked(const Array& points, const Array& start, const Array& segment,
                         const Array& length, const Array& safe, const Array& along,
                         const Array& clearance, long rows, long columns, double origin_x,
                         double origin_y, double resolution, double x, double y,
                         double min_clearance, double check_distance) {
  // The domain: a polyline of at least one point, finite; a grid of at
  // least one cell that ``clearance`` fills; a finite position.
  const py::ssize_t segments = length.size();
  if (points.size() != 2 * (segments + 1) || start.size() != 2 * segments ||
      segment.size() != 2 * segments || safe.size() != segments ||
      along.size() != segments + 1 || rows < 1 || columns < 1 ||
      clearance.size() != rows * columns || !fpm::all_finite(points.data(), points.size()) ||
      !fpm::all_finite(start.data(), start.size()) ||
      !fpm::all_finite(segment.data(), segment.size()) ||
      !fpm::all_finite(length.data(), length.size()) ||
      !fpm::all_finite(safe.data(), safe.size()) ||
      !fpm::all_finite(along.data(), along.size()) || !std::isfinite(x) || !std::isfinite(y))
    return not_implemented();
  const fpm::Polyline line{start.data(), segment.data(), length.data(), safe.data(),
                           values_of(along), static_cast<size_t>(segments)};
  const fpm::GridMap map{origin_x, origin_y, resolution, rows, columns, clearance.data()};
  double blocked[2];
  if (!fpm::first_blocked(line, points.data(), map, x, y, min_clearance, check_distance,
                          blocked))
    return py::none();
  return py::make_tuple(blocked[0], blocked[1]);
}

py::object follow_poses(const Array& X_WR, const Flags& constrained, const Flags& admissible,
                        const Flags& leads_on, const Array& bin_headings,
                        const Array& clearance, bool start_snapped, const Array& start,
                        const Array& segment, const Array& length, const Array& safe,
                        const Array& along, double x, double y, double theta, double lookahead,
                        double resolution, double previous, int heading_bins,
                        double turn_tolerance) {
  // The domain: sizes that pair (n poses, the polyline of their n
  // positions, K bins), finite numbers (the clearance may be infinite, not
  // NaN), at least one pose.
  const py::ssize_t n = X_WR.size() / 3, K = bin_headings.size();
  if (n < 1 || X_WR.size() != 3 * n || constrained.size() != n || admissible.size() != n * K ||
      leads_on.size() != n * K || K < 1 || clearance.size() != n || along.size() != n ||
      start.size() != 2 * (n - 1) || segment.size() != 2 * (n - 1) || length.size() != n - 1 ||
      safe.size() != n - 1 || heading_bins < 1 || heading_bins > 3600 ||
      !fpm::all_finite(X_WR.data(), X_WR.size()) ||
      !fpm::all_finite(bin_headings.data(), K) || !fpm::all_finite(start.data(), start.size()) ||
      !fpm::all_finite(segment.data(), segment.size()) ||
      !fpm::all_finite(length.data(), length.size()) ||
      !fpm::all_finite(safe.data(), safe.size()) || !fpm::all_finite(along.data(), n) ||
      !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(theta) ||
      !std::isfinite(lookahead) || !std::isfinite(resolution) || !std::isfinite(previous))
    return not_implemented();
  for (py::ssize_t k = 0; k < n; ++k)
    if (std::isnan(clearance.data()[k])) return not_implemented();
  const fpm::PosePathView view{X_WR.data(),  constrained.data(), admissible.data(),
                               leads_on.data(), bin_headings.data(), clearance.data(),
                               start_snapped, static_cast<long>(n), static_cast<long>(K),
                               start.data(), segment.data(), length.data(), safe.data(),
                               along.data(), static_cast<long>(n)};
  py::array_t<double> bins(heading_bins);
  const fpm::PoseFollowingResult r =
      fpm::follow_poses(view, x, y, theta, lookahead, resolution, previous, heading_bins,
                        turn_tolerance, bins.mutable_data());
  if (!r.valid) return not_implemented();
  py::object table = r.all_admissible ? py::object(py::none()) : py::object(std::move(bins));
  return py::make_tuple(r.progress, r.heading, table, r.carrot, r.held, r.clearance);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The compiled per-step kernels of fpm_drake.fpm (see src/fpm_core/README.md).";
  m.attr("TIE_TOLERANCE") = fpm::kTieTolerance;
  m.attr("ARC_EDGE_TOLERANCE") = fpm::kArcEdgeTolerance;
  m.attr("HYSTERESIS_WINDOW") = fpm::kHysteresisWindow;
  m.attr("RECEDE_DIRECTIONS") = fpm::kRecedeDirections;
  m.attr("RECEDE_TOLERANCE") = fpm::kRecedeTolerance;
  m.attr("NARROW_HYSTERESIS") = fpm::kNarrowHysteresis;
  m.attr("RANGE_UNKNOWN") = fpm::kRangeUnknown;
  m.attr("MIN_DIRECTIONS") = fpm::kMinDirections;
  m.attr("MAX_DIRECTIONS") = fpm::kMaxDirections;
  m.attr("SEIZED_SPEED") = fpm::kSeizedSpeed;
  m.attr("SEIZED_TURNING") = fpm::kSeizedTurning;
  m.attr("STOPPED") = fpm::kStopped;
  m.attr("PLAN_CLEARANCE_FLOOR") = fpm::kPlanClearanceFloor;
  m.attr("JAM_TIME") = fpm::kJamTime;
  m.attr("HEADING_BINS") = fpm::kHeadingBins;
  m.attr("EVIDENCE") = py::make_tuple(fpm::kEvidenceHit, fpm::kEvidenceMiss, fpm::kEvidenceLimit);
  m.attr("STATUS_CODES") = py::make_tuple(fpm::kOk, fpm::kSlowed, fpm::kStoppedObstacle,
                                          fpm::kStoppedStale, fpm::kStoppedBlackout,
                                          fpm::kRotationHeld);
  python_hypot_function = py::object(py::module_::import("math").attr("hypot")).release().ptr();
  m.def("translational_decision", &translational_decision);
  m.def("grid_cost_to_go", &grid_cost_to_go);
  m.def("follow_poses", &follow_poses);
  m.def("first_blocked", &first_blocked);
  m.def("poses_blocked", &poses_blocked);
  m.def("centred_pose_clearance", &centred_pose_clearance);
  m.def("obstacle_pmfs", &obstacle_pmfs);
  m.def("swept_clearance", &swept_clearance);
  m.def("align", &align);
  m.def("rotational_decision", &rotational_decision);
  m.def("sector_clearance", &sector_clearance);
  m.def("scan_returns", &scan_returns);
  m.def("motion_allowed", &motion_allowed);
  m.def("carrot", &carrot);
  m.def("update_tracks", &update_tracks);
  m.def("control_step", &control_step);
  m.def("wheel_speeds", &wheel_speeds);
  m.def("wheel_step", &wheel_step);
  m.def("tracking_force", &tracking_force);
  m.def("update_evidence", &update_evidence);
  m.def("range_scan", &range_scan);
  m.def("detect_obstacles", &detect_obstacles);
}
