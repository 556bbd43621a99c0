// The per-step numeric kernels, in plain C++ (no Python): each one mirrors a
// function of fpm_drake.fpm operation for operation (see numpy_like.hpp).
// Inputs are finite where a kernel says so; the Python side falls back to the
// numpy reference where they are not (module.cpp returns NotImplemented there).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fpm {

// capsule.Capsule: Ca, CL, CR.
struct Capsule {
  double radius;
  double left;
  double right;
  double reach() const;  // Ca + max(CL, CR)
};

// A read-only run of doubles.
struct Values {
  const double* data;
  size_t size;
  double operator[](size_t i) const { return data[i]; }
};

// Obstacles in the robot frame: centres (x, y) interleaved, and radii.
struct Obstacles {
  const double* xy;
  const double* radii;
  size_t count;
  double x(size_t j) const { return xy[2 * j]; }
  double y(size_t j) const { return xy[2 * j + 1]; }
};

// --- capsule.py -----------------------------------------------------------

// capsule_signed_distance for one point.
double capsule_signed_distance(const Capsule& capsule, double x, double y);

// The squared distance from a point to the segment P_R P_L (what
// capsule_signed_distance takes the root of).
double segment_squared_distance(const Capsule& capsule, double x, double y);

// swept_clearance: out has headings.size entries.
void swept_clearance(const Capsule& capsule, const Obstacles& obstacles, Values headings,
                     double direction, double travel, double exact_below, double* out);

// --- translational.py -----------------------------------------------------

// obstacle_pmfs for K capsules: out is K × N, row-major. Obstacles finite.
void obstacle_pmfs(long num_directions, const std::vector<Capsule>& capsules,
                   const Obstacles& obstacles, double safety_distance, double sensing_range,
                   double travel, double* out);

// goal_pmf; goal_distance is math.hypot of the goal (Python's own hypot).
void goal_pmf(long num_directions, double g_x, double g_y, double goal_distance,
              double epsilon, double eta, double* out);

// defuzzify; previous_direction NaN for None.
long defuzzify(const double* directions, const double* mu_mix, long n,
               double preferred_direction, double previous_direction, double hysteresis);

struct TranslationalParams {
  double safety_distance, sensing_range, epsilon, eta, v_max, v_min, hysteresis;
  double approach_radius, recede_speed, goal_snap_radius, approach_deceleration, control_period;
};

struct TranslationalResult {
  double phi_out;
  double v_out;
  long index;
};

// translational_decision; travel is notch_travel's (or +inf for ever),
// goal_distance math.hypot(p_RG), previous_direction NaN for None. Writes
// μ_g^t, μ_o^t, μ_mix^t (N each) and, if mu_narrow is not null, the narrow
// outline's μ_o^t.
TranslationalResult translational_decision(long num_directions, const Capsule& capsule,
                                           const Obstacles& obstacles, double g_x, double g_y,
                                           double goal_distance, double travel,
                                           double previous_direction,
                                           const TranslationalParams& params, double* mu_goal,
                                           double* mu_obstacle, double* mu_mix,
                                           double* mu_narrow);

// --- passage.py -----------------------------------------------------------

struct PassageParams {
  double safety_distance, sensing_range, epsilon, eta;
  double enter_gain, margin, exit_margin, slack, min_travel, horizon;
  long num_headings;
};

struct AlignmentInput {
  bool aligning;
  long side;
  double narrow_direction;
  double travelled;
};

struct AlignmentResult {
  bool has_target;
  double target;
  bool aligning;  // the next state: (aligning, side, narrow_direction, travelled kept or 0)
  long side;
  bool keeps_travelled;
  double narrow_direction;
  double grade;
  double clearance_now;
};

// align (after applies(params)); mu_goal / mu_obstacle_narrow null to compute.
AlignmentResult align(long num_directions, const Capsule& capsule, const Obstacles& obstacles,
                      double g_x, double g_y, double goal_distance, double usual_heading,
                      double current_best, const AlignmentInput& state, const double* mu_goal,
                      const double* mu_obstacle_narrow, const PassageParams& params);

// --- rotational.py --------------------------------------------------------

struct RotationalParams {
  double sensing_range, alpha, epsilon, eta;
  bool enabled, front_back_symmetric;
  double window_half_width, omega_max, omega_min, omega_gain, heading_deadband, hysteresis;
  double goal_heading_radius, goal_snap_radius, control_period;
};

struct RotationalResult {
  double phi_ori, omega;
  long index;
  double heading;
};

// rotational_decision; contour is capsule_contour_on_grid (N values),
// goal_distance math.hypot(p_RG); previous_target NaN for None. Writes μ_g^r,
// μ_o^r, μ_mix^r and h (N each).
RotationalResult rotational_decision(long num_directions, Values ranges, const double* contour,
                                     double g_x, double g_y, double goal_distance,
                                     double goal_heading, double previous_target,
                                     bool has_aligned, double aligned_heading, double turning,
                                     const RotationalParams& params, double* mu_goal,
                                     double* mu_obstacle, double* mu_mix, double* h);

// --- safety.py ------------------------------------------------------------

// sector_clearance; false where it cannot see (the reference's None).
bool sector_clearance(Values ranges, const double* contour, double direction, double half_width,
                      double* clearance);

// translation_scale: the factor in [0, 1] and the status (constants.hpp) for
// moving along ``direction``, from the sector's clearance.
void translation_scale(Values ranges, const double* contour, double direction, double half_width,
                       double stop_clearance, double slow_clearance, double* scale,
                       long* status);

struct ScanReturns {
  std::vector<double> points;  // interleaved (x, y)
  double clearance;
  bool seeing;
};

// scan_returns; units are grid_unit_vectors (N × 2, row-major).
ScanReturns scan_returns(const Capsule& capsule, Values ranges, const double* units);

// Whether motion_allowed's samples of ``rotation`` and (t_x, t_y) are as few
// as the reference can hold (finite, at most 1e7 either way): its domain.
bool motion_samples_fit(long num_ranges, double rotation, double t_x, double t_y);

// motion_allowed after its first two checks (a motion, a scan that sees).
bool motion_allowed(const Capsule& capsule, const double* points, size_t count, double now,
                    long num_ranges, double rotation, double t_x, double t_y,
                    double stop_clearance);

// --- planner/path_following.py --------------------------------------------

// A Polyline's per-segment geometry: ``segments`` segments, their first
// points and vectors (x, y interleaved), lengths and safe lengths, and the
// path length up to each of the segments + 1 points.
struct Polyline {
  const double* start;
  const double* segment;
  const double* length;
  const double* safe;
  Values along;
  size_t segments;
};

// A grid-shaped map of values (GridSpec and its array, row-major).
struct GridMap {
  double origin_x, origin_y, resolution;
  long rows, columns;
  const double* values;
  // GridSpec.flat_cells_xy at one point: the flat (row-major) index of the
  // cell holding it, −1 outside (GridSpec._rounded_xy, then the grid's bounds).
  long long cell(double x, double y) const;
  // GridSpec.sample at one point: the value of the cell holding it, +inf outside.
  double sample(double x, double y) const;
};

// Polyline.nearest: the segment holding the path point nearest (p_x, p_y)
// (the first of equals; NaN first, as np.argmin) and that point's fraction
// along it, for a path of at least one segment.
void nearest_on(const Polyline& line, double p_x, double p_y, long* segment, double* t);

struct CarrotResult {
  double x, y;              // the carrot
  double ahead_x, ahead_y;  // from it to the point a lookahead further on
  long segment;             // the path segment it lies on
  double remaining;
  long index;               // the segment of the path point nearest the robot
};

// carrot for a path of at least one segment; ``step`` the candidates'
// spacing, ``map`` the clearance map (null: none). The heading (atan2 of
// ahead, or of the segment where ahead is ~0) is the caller's.
CarrotResult carrot(const Polyline& line, double p_x, double p_y, double lookahead, double step,
                    const GridMap* map, double min_clearance);

// --- tracking.py ----------------------------------------------------------

// Tracks: ``count`` rows (positions and velocities x, y interleaved).
struct TrackTable {
  const long long* ids;
  const double* position;
  const double* velocity;
  const double* radius;
  const double* last_seen;
  const long long* hits;
  const bool* agent;
  size_t count;
  long long next_id;
  double stamp;
};

struct TrackerParams {
  double gate, max_speed, alpha, beta, forget_after;
};

// The Tracks after update_tracks (their stamp is t).
struct TrackUpdate {
  std::vector<long long> ids;
  std::vector<double> position, velocity, radius, last_seen;
  std::vector<long long> hits;
  std::vector<bool> agent;
  long long next_id;
};

// update_tracks: ``detections`` centres (x, y interleaved), radii and agent flags.
TrackUpdate update_tracks(const TrackTable& tracks, const double* centres, const double* radii,
                          const bool* agent, size_t detections, double t,
                          const TrackerParams& params);

// --- planar_scene.py ------------------------------------------------------

// A planar scene: circles (x, y, r) and rectangles (x, y, yaw, h_x, h_y),
// row-major, and which rectangles are movable. Finite.
struct Scene {
  const double* circles;
  size_t num_circles;
  const double* boxes;
  size_t num_boxes;
  const bool* movable;
};

// range_scan over the direction grid (its cos, sin); out: N each.
void range_scan(const Scene& scene, double x, double y, double theta, Values cos_R, Values sin_R,
                double max_range, double* ranges, bool* hit_box, bool* hit_movable);

// detect_obstacles over the direction grid: the circles in range, then the
// scan's hits on rectangles (radius 0); returns how many are circles.
size_t detect_obstacles(const double* circles, size_t num_circles, double x, double y,
                        double theta, double sensing_range, Values ranges, const bool* hit_box,
                        Values cos_R, Values sin_R, std::vector<double>* p_RQ,
                        std::vector<double>* radii);

// --- se2/route.py ----------------------------------------------------------

// grid_cost_to_go: ``cost`` (rows, columns) row-major, finite where a cell
// is passable and then > 0; ``steps`` (di, dj) interleaved with their
// ``half_lengths`` (half the step's length [m]); ``sources`` flat cells.
// out: distance (rows * columns), +inf where no source joins.
void grid_cost_to_go(const double* cost, long rows, long columns, const long* steps,
                     const double* half_lengths, int num_steps, const long long* sources,
                     size_t num_sources, double* distance);

// --- se2/validity.py --------------------------------------------------------

// centred_pose_clearance: ``clearance`` (rows, columns) row-major; ``n``
// poses (n × 3: x, y in centred cell units, θ); the footprint's ``m`` core
// points (m × 2) [m], m >= 1, and its radius. out: least (n), the least
// clearance of the cells nearest the turned core points (both where a
// point lies half way; 0 outside the grid), less the radius.
void centred_pose_clearance(const double* clearance, long rows, long columns,
                            const double* poses, long n, const double* core, long m,
                            double radius, double resolution, double* least);

// --- guidance_step.py -------------------------------------------------------

// A pose path (n poses, K heading bins) and the Polyline of its positions
// (``points`` = n points, n − 1 segments), row-major, finite.
struct PosePathView {
  const double* X_WR;          // n × 3
  const bool* constrained;     // n
  const bool* admissible;      // n × K
  const bool* leads_on;        // n × K
  const double* bin_headings;  // K
  const double* clearance;     // n
  bool start_snapped;
  long poses, bins;
  const double* start;    // (n − 1) × 2
  const double* segment;  // (n − 1) × 2
  const double* length;   // n − 1
  const double* safe;     // n − 1
  const double* along;    // n
  long points;
};

struct PoseFollowingResult {
  double progress, heading, carrot, clearance;
  bool held, all_admissible, valid;
};

// first_blocked: ``line``, finite, and its segments + 1 ``points`` (one
// point: no segment); ``map`` the clearance. out: the first point
// blocked, in ``blocked`` (x, y); false if none.
bool first_blocked(const Polyline& line, const double* points, const GridMap& map, double x,
                   double y, double min_clearance, double check_distance, double* blocked);

// poses_blocked: the pose path's ``n`` poses (X_WR n × 3, finite), their
// path lengths ``along`` (n, sorted) and planned clearances; ``clearance``
// (rows × columns) on the grid; the footprint's ``m`` core points and its
// radius (not zero). n >= 1.
bool poses_blocked(const double* along, long n, const double* X_WR, const double* planned,
                   double kept, double progress, double check_distance, const double* clearance,
                   long rows, long columns, double origin_x, double origin_y, double resolution,
                   const double* core, long m, double radius);

// follow_poses; out: ``admissible`` (heading_bins), unless all_admissible.
// Not valid where the reference raises (a previous progress past the path).
PoseFollowingResult follow_poses(const PosePathView& path, double x, double y, double theta,
                                 double lookahead, double resolution, double previous,
                                 int heading_bins, double turn_tolerance, double* admissible);

// --- wheel_step.py --------------------------------------------------------

// Eq. (23)'s wheel speeds ``twist @ J.T`` for J (n × 3, row-major), summed in
// the order numpy's BLAS product sums a row of three on the x86-64 machines
// this is built for: 0 + fma(J_i2, ω, fma(J_i0, v_x, J_i1·v_y)). The Python side
// checks that order against numpy's product before it uses the kernel.
void wheel_speeds(const double* jacobian, size_t n, const double* twist, double* speeds);

struct WheelStepInputs {
  const double* jacobian;  // n × 3
  size_t wheels;
  double max_wheel_speed, control_period, motor_time_constant, now;
  long failed_wheel, response;
  const double* suspect_counts;       // n
  const double* last_measured;        // n
  const double* last_command;         // n
  const double* command_before_last;  // n
  const double* measured;             // n
  const double* twist;                // 3
  bool roller_move;
};

struct WheelStepResult {
  double scale;
  long failed_wheel, response;
  bool valid;  // false: a roller move, which the reference judges
};

// wheel_step; out: twist (3), wheel speeds (n), suspect counts (n).
WheelStepResult wheel_step(const WheelStepInputs& in, double* twist, double* speeds,
                           double* suspect_counts);

// --- planner/evidence.py ---------------------------------------------------

// A range scan from (x, y, θ): ranges and robot-frame directions (beams),
// the beams' movable flags (nullptr: none).
struct EvidenceScan {
  double x, y, theta;
  const double* ranges;
  const double* directions;
  const bool* movable;
  size_t beams;
  double max_range;
};

// update_evidence with no movers, in place on ``evidence`` (the grid's cells,
// int16; ``grid.values`` unused). The caller checks the pose, the resolution
// and the range finite, and the samples a beam (np_arange_count) bounded.
void update_evidence(const GridMap& grid, const EvidenceScan& scan, int16_t* evidence);

// --- kinematics.py: tracking_force ---------------------------------------

// kinematics.TrackingLaw, with the indices checked against the state and the
// generalized force by the caller.
struct TrackingLawView {
  const double* forward;  // 3 × wheels, row-major
  size_t wheels;
  size_t theta_index, velocity_index, force_index, num_velocities;
  const size_t* wheel_velocity;  // wheels
  const size_t* wheel_state;     // wheels
  double mass, inertia, time_constant, max_force, max_torque, wheel_gain, wheel_radius;
};

// tracking_force into ``generalized`` (num_velocities); ``hypot`` is Python's.
void tracking_force(const TrackingLawView& law, const double* x, const double* motors,
                    double (*hypot)(double, double), double* generalized);

// --- step.py --------------------------------------------------------------

// The numbers control_step reads from its parameters (FpmParams, the
// wheels, the drive's lag), with the tables made once per process in
// Python: the capsule's contour and the beams' unit vectors on the grid.
struct StepParams {
  long n;
  Capsule capsule;
  const double* contour;  // capsule_contour_on_grid (n)
  const double* units;    // grid_unit_vectors (n × 2)
  TranslationalParams t;  // d_s the parameters' own
  double travel;          // translational.travel
  double plan_clearance_margin;
  bool with_narrow;       // passage.applies
  PassageParams passage;
  RotationalParams r;     // alpha resolved (FpmParams.alpha)
  bool safety_enabled;
  double stale_timeout, min_valid_fraction, sector_half_width, stop_clearance, slow_clearance;
  double control_period, tau;
  bool tracking;          // tracks observed (none of them live)
  const double* jacobian;  // wheels × 3
  size_t wheels;
  double max_wheel_speed;
  double (*hypot)(double, double);  // Python's own math.hypot (not libm's)
};

struct StepObservation {
  double time;
  const double* robot_state;  // RobotState (6)
  const double* goal;         // Goal (3)
  Obstacles obstacles;        // finite
  Values ranges;              // n
  double scan_stamp, valid_fraction;
  const double* scan_pose;    // the scan's X_WR (3)
  const double* measured;     // wheels
  bool has_planned_heading;
  double planned_heading;
  const double* admissible;   // HEADING_BINS, with a planned heading
  bool has_planned_clearance;
  double planned_clearance;
};

// The held memory (ControllerMemory's fields; no seized wheel stopping the robot).
struct StepMemory {
  const double* translational_command;  // 5
  const double* rotational_command;     // 4
  const double* alignment;              // 6, its side finite
  long failed_wheel, response;
  const double* suspect_counts;         // wheels
  const double* last_command;           // wheels
  const double* command_before_last;    // wheels
  const double* last_measured;          // wheels
  const double* last_sight;             // 3 + n
  double stopped_steps;
};

// control_step for a robot whose tracks (if any) hold no other robot and
// nothing moving (PMFs kept or not): out is the next memory, ControllerMemory's fields in order
// without the PMFs (5 + 4 + 2 + 2 + 6 + wheels + 3 + 1 + 2 + 4·wheels + 3 + n
// + 1), and, if ``pmfs`` is not null, the step's PMFs there (PMF_OUTPUTS'
// order, 7 × n). False, nothing meant, where the reference must run: the
// blind stand with tracking, a jam's slide, inputs outside a kernel's domain.
bool control_step(const StepParams& params, const StepObservation& observation,
                  const StepMemory& memory, double* out, double* pmfs);

}  // namespace fpm
