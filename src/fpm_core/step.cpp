// fpm_drake/fpm/step.py: one control step of a robot with no live tracks
// (control_step: _decide's static path and _wheel_step), through the
// kernels of the other files. The cases the kernel does not take (a seized
// wheel, the blind stand with tracking, a jam's slide) are refused before any
// output is written; the caller then runs the reference.
#include <cmath>
#include <vector>

#include "constants.hpp"
#include "kernels.hpp"
#include "numpy_like.hpp"

namespace fpm {

namespace {

// step._in_robot_frame: NaN stays NaN (the reference's None).
double in_robot_frame(double angle_W, double theta) {
  return std::isnan(angle_W) ? kNaN : wrap_angle(angle_W - theta);
}

// The motion_allowed adapter's checks before the kernel, and the binding's
// domain; false in ``valid`` where the reference must judge.
bool judged_motion(const StepParams& p, const ScanReturns& returns, double rotation, double t_x,
                   double t_y, bool* valid) {
  if (rotation == 0.0 && t_x == 0.0 && t_y == 0.0) return true;
  if (!returns.seeing) return false;
  if (returns.points.empty()) return true;
  if (!motion_samples_fit(p.n, rotation, t_x, t_y)) {
    *valid = false;
    return false;
  }
  return motion_allowed(p.capsule, returns.points.data(), returns.points.size() / 2,
                        returns.clearance, p.n, rotation, t_x, t_y, p.stop_clearance);
}

}  // namespace

bool control_step(const StepParams& p, const StepObservation& o, const StepMemory& m,
                  double* out, double* pmfs) {
  const long n = p.n;
  const size_t wheels = p.wheels;
  const double* state = o.robot_state;
  const double theta = state[2];
  // goal_in_robot_frame.
  const double c = std::cos(theta), s = std::sin(theta);
  const double d_x = o.goal[0] - state[0], d_y = o.goal[1] - state[1];
  const double g_x = c * d_x + s * d_y, g_y = c * d_y - s * d_x;
  const double goal_heading = wrap_angle(o.goal[2] - theta);
  const double goal_distance = p.hypot(g_x, g_y);  // Python's own math.hypot
  long fault = kOk;
  if (p.safety_enabled) {  // safety.sensor_fault
    if (o.time - o.scan_stamp > p.stale_timeout + 1e-9)
      fault = kStoppedStale;
    else if (o.valid_fraction < p.min_valid_fraction)
      fault = kStoppedBlackout;
  }
  // Tracking on, blind: the reference stands and evades what it tracked.
  if (p.tracking && fault != kOk) return false;

  // Translation, eqs. (4)–(15): the notches' d_s (notch_safety_distance).
  TranslationalParams t = p.t;
  if (o.has_planned_clearance && std::isfinite(o.planned_clearance) &&
      !(p.plan_clearance_margin < 0.0))
    t.safety_distance = py_min(p.t.safety_distance,
                               py_max(kPlanClearanceFloor * p.t.safety_distance,
                                      o.planned_clearance - p.plan_clearance_margin));
  const double travel = p.travel <= 0.0 ? kInf : py_min(p.travel, goal_distance);
  if (!std::isfinite(g_x) || !std::isfinite(g_y) || std::isnan(travel)) return false;
  std::vector<double> mu(4 * static_cast<size_t>(n));
  double* mu_goal = mu.data();
  double* mu_obstacle = mu_goal + n;
  double* mu_mix = mu_obstacle + n;
  double* mu_narrow = p.with_narrow ? mu_mix + n : nullptr;
  const TranslationalResult translational = translational_decision(
      n, p.capsule, o.obstacles, g_x, g_y, goal_distance, travel,
      in_robot_frame(m.translational_command[4], theta), t, mu_goal, mu_obstacle, mu_mix,
      mu_narrow);
  double direction = translational.phi_out;
  double v_x = translational.v_out * std::cos(translational.phi_out);
  double v_y = translational.v_out * std::sin(translational.phi_out);
  if (!std::isfinite(direction)) return false;

  double scale = 1.0, stopped_steps = 0.0;
  long status = kOk;
  // The drive's lag: the coast after the step (R_WRᵀ v·τ).
  const double v_x_W = state[3], v_y_W = state[4];
  const double coast_x = (c * v_x_W + s * v_y_W) * p.tau;
  const double coast_y = (-s * v_x_W + c * v_y_W) * p.tau;
  ScanReturns returns{{}, kInf, false};
  if (p.safety_enabled && fault == kOk) returns = scan_returns(p.capsule, o.ranges, p.units);
  bool valid = true;
  if (p.safety_enabled) {
    if (fault == kOk) {
      long governed;
      translation_scale(o.ranges, p.contour, direction, p.sector_half_width, p.stop_clearance,
                        p.slow_clearance, &scale, &governed);
      status = governed != kOk ? governed : kOk;
      if (scale > 0.0 &&
          !judged_motion(p, returns, 0.0, scale * v_x * p.control_period + coast_x,
                         scale * v_y * p.control_period + coast_y, &valid)) {
        scale = 0.0, status = kStoppedObstacle;
      }
      if (!valid) return false;
      if (scale == 0.0 && (v_x != 0.0 || v_y != 0.0)) {
        stopped_steps = m.stopped_steps + 1.0;
        if (stopped_steps * p.control_period >= kJamTime) return false;  // the slide's
      }
    } else {
      scale = 0.0, status = fault;
    }
  }
  double* command = out;  // TranslationalCommand
  command[0] = scale * v_x, command[1] = scale * v_y, command[2] = direction;
  command[3] = translational.v_out, command[4] = wrap_angle(theta + direction);
  double* rotational_command = out + 5;
  double* translational_safety = out + 9;
  translational_safety[0] = static_cast<double>(status), translational_safety[1] = scale;
  double* rotational_safety = out + 11;
  double* alignment_out = out + 13;

  // Passage alignment (ours), from the same translational decision.
  const double* held_a = m.alignment;  // AlignmentStatus
  const bool was_aligning = held_a[0] != 0.0;  // NaN too, as Python's truth
  const double narrow_R = in_robot_frame(held_a[2], theta);
  const double travelled = was_aligning ? p.hypot(state[0] - held_a[4], state[1] - held_a[5])
                                        : 0.0;
  bool has_target = false, aligning = false;
  double target_R = kNaN, narrow_direction = kNaN;
  long side = 0;
  if (p.with_narrow) {  // passage.applies
    // rotational.desired_heading, the usual heading.
    const double bearing = std::atan2(g_y, g_x);
    const double weight = py_min(
        1.0, py_max(0.0, (2.0 * p.r.goal_heading_radius - goal_distance) / p.r.goal_heading_radius));
    const double usual = wrap_angle(bearing + weight * wrap_angle(goal_heading - bearing));
    if (!std::isfinite(usual)) return false;
    const AlignmentInput held{was_aligning, static_cast<long>(held_a[1]), narrow_R, travelled};
    const AlignmentResult a = align(n, p.capsule, o.obstacles, g_x, g_y, goal_distance, usual,
                                    np_max(mu_mix, static_cast<size_t>(n)), held, mu_goal,
                                    mu_narrow, p.passage);
    has_target = a.has_target, target_R = a.target;
    aligning = a.aligning, side = a.side;
    narrow_direction = a.narrow_direction;
  }
  const bool entry_kept = was_aligning && aligning;
  alignment_out[0] = aligning ? 1.0 : 0.0;
  alignment_out[1] = static_cast<double>(side);
  alignment_out[2] = std::isfinite(narrow_direction) ? wrap_angle(theta + narrow_direction) : kNaN;
  alignment_out[3] = has_target ? wrap_angle(theta + target_R) : kNaN;
  alignment_out[4] = entry_kept ? held_a[4] : state[0];
  alignment_out[5] = entry_kept ? held_a[5] : state[1];

  // Rotation, eqs. (16)–(20): passage alignment's heading where the heading
  // plan admits it, else the plan's, else the usual one.
  const double* held_r = m.rotational_command;  // RotationalCommand
  bool has_aligned = has_target;
  double aligned = target_R;
  if (o.has_planned_heading) {
    const double planned_R = in_robot_frame(o.planned_heading, theta);
    if (!std::isnan(o.planned_heading)) {  // (planned_R may still be NaN: inf)
      bool replace = !has_aligned;
      if (!replace) {  // heading_bin(theta + target_R): the grid's index over the bins
        const double angle = theta + aligned;
        if (!std::isfinite((angle + kPi) * static_cast<double>(kHeadingBins) / kTwoPi))
          return false;  // round() raises there
        replace = o.admissible[grid_index(angle, kHeadingBins)] == 0.0;
      }
      if (replace) has_aligned = true, aligned = planned_R;
    }
  }
  if (has_aligned && !std::isfinite(aligned)) return false;  // the kernel's domain
  std::vector<double> rotational_mu(4 * static_cast<size_t>(n));
  double* r_mu = rotational_mu.data();
  const RotationalResult rotational = rotational_decision(
      n, o.ranges, p.contour, g_x, g_y, goal_distance, goal_heading,
      in_robot_frame(held_r[2], theta), has_aligned, has_aligned ? aligned : kNaN, held_r[0],
      p.r, r_mu, r_mu + n, r_mu + 2 * n, r_mu + 3 * n);
  double omega = rotational.omega;
  long rotation_status = kOk;
  if (p.safety_enabled && omega != 0.0) {
    rotation_status = fault;
    const double turn = omega * p.control_period + state[5] * p.tau;
    if (rotation_status == kOk && turn != 0.0 &&
        !judged_motion(p, returns, turn, scale * v_x * p.control_period + coast_x,
                       scale * v_y * p.control_period + coast_y, &valid))
      rotation_status = kRotationHeld;
    if (!valid) return false;
    if (rotation_status != kOk) omega = 0.0;
  }
  rotational_command[0] = omega, rotational_command[1] = rotational.phi_ori;
  rotational_command[2] = wrap_angle(theta + rotational.phi_ori);
  rotational_command[3] = wrap_angle(theta + rotational.heading);
  rotational_safety[0] = static_cast<double>(rotation_status);
  rotational_safety[1] = omega == rotational.omega ? 1.0 : 0.0;

  // The wheels: eq. (23) with saturation, the seized-wheel check.
  double* wheel_speeds = out + 19;
  double* twist = wheel_speeds + wheels;
  double* saturation = twist + 3;
  double* actuator = saturation + 1;
  double* suspects = actuator + 2;
  double* last_command = suspects + wheels;
  double* command_before_last = last_command + wheels;
  double* last_measured = command_before_last + wheels;
  double* last_sight = last_measured + wheels;
  double* stopped = last_sight + 3 + n;
  const double twist_command[3] = {command[0], command[1], omega};
  const WheelStepInputs in{p.jacobian,        wheels,       p.max_wheel_speed, p.control_period,
                           p.tau,             o.time,       m.failed_wheel,    m.response,
                           m.suspect_counts,  m.last_measured, m.last_command,
                           m.command_before_last, o.measured, twist_command, false};
  const WheelStepResult w = wheel_step(in, twist, wheel_speeds, suspects);
  if (!w.valid) return false;
  saturation[0] = w.scale;
  actuator[0] = static_cast<double>(w.failed_wheel), actuator[1] = static_cast<double>(w.response);
  for (size_t i = 0; i < wheels; ++i) {
    last_command[i] = wheel_speeds[i];
    command_before_last[i] = m.last_command[i];
    last_measured[i] = o.measured[i];
  }
  if (fault == kOk) {
    for (long a = 0; a < 3; ++a) last_sight[a] = o.scan_pose[a];
    for (long k = 0; k < n; ++k) last_sight[3 + k] = o.ranges[static_cast<size_t>(k)];
  } else {
    for (long k = 0; k < 3 + n; ++k) last_sight[k] = m.last_sight[k];
  }
  stopped[0] = stopped_steps;
  if (pmfs != nullptr) {  // PMF_OUTPUTS: μ_g^t, μ_o^t, μ_mix^t, μ_g^r, μ_o^r, μ_mix^r, h
    const double* tables[7] = {mu_goal, mu_obstacle, mu_mix, r_mu, r_mu + n, r_mu + 2 * n,
                               r_mu + 3 * n};
    for (long k = 0; k < 7; ++k)
      for (long i = 0; i < n; ++i) pmfs[k * n + i] = tables[k][i];
  }
  return true;
}

}  // namespace fpm
