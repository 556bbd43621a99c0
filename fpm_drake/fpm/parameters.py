"""FPM parameters as dataclasses; defaults are the paper's §4 values.

Values the paper does not give (ω limits, ζ, N, the control period, …) have
documented defaults chosen for the paper's §4.2 gap; docs/design.md §7.1 lists them.

Every dataclass validates itself on construction and again through
``validate()`` (the YAML loader calls it after filling the fields), raising
:class:`fpm_drake.fpm.validation.ParameterError` (a ``ValueError``) that names the
parameter and its allowed range.

This module does not use ``from __future__ import annotations``: Drake's
YAML loader reads the dataclasses' field types at run time.
"""


import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.directions import MAX_DIRECTIONS, MIN_DIRECTIONS
from fpm_drake.fpm.kinematics import max_body_speed, max_turn_rate, wheel_jacobian
from fpm_drake.fpm.validation import bounded, check_fields, flag, require_choice

MIN_CONTROL_PERIOD = 1e-3
"""[s] the shortest control period: a step costs about a millisecond of
computing, so a shorter period cannot run in reasonable time."""
MAX_CONTROL_PERIOD = 1.0
"""[s] the longest control period (the robot moves up to v_max·T blind)."""
MAX_SENSING_RANGE = 50.0
"""[m] the longest sensing range accepted: every beam is sampled along its
length for the sensed map, so memory grows with it."""


@dataclass
class TranslationalParams:
    """Translational FPM (paper §3.2–3.3, eqs. 4–15)."""

    # a [m], eq. (8): obstacles at or beyond it get no PMF; also the range
    # sensor's maximum range (the map sampling grows with it).
    sensing_range: float = bounded(4.0, low=0.0, low_inclusive=False, high=MAX_SENSING_RANGE)
    # d_s [m], eq. (9): extra clearance kept to obstacles.
    safety_distance: float = bounded(0.3, low=0.0)
    # ε [m], eq. (12): below this goal distance the goal PMF's height
    # g_a = ‖r_rg‖/ε shrinks, so the robot slows to a stop.
    epsilon: float = bounded(1.0, low=0.0, low_inclusive=False)
    # η, eq. (13): g_b = η·g_a, the goal PMF's grade opposite the goal.
    eta: float = bounded(0.2, low=0.0, high=1.0, high_inclusive=False)
    # v_max [m/s], eq. (15).
    v_max: float = bounded(0.5, low=0.0, low_inclusive=False)
    # v_min [m/s], eq. (15).
    v_min: float = bounded(0.0, low=0.0, high="v_max")
    # Keep moving near the previous direction while its grade is at least
    # (1 − hysteresis) of the best (translational.defuzzify): the robot commits
    # to one side of an obstacle instead of alternating (0 in the paper's
    # scenarios, whose Method I then stays in front of the columns).
    hysteresis: float = bounded(0.1, low=0.0, high=1.0)
    # [m] final approach (ours): within this goal distance, when the capsule
    # can move straight to the goal keeping d_s (or what it keeps already, or
    # what it keeps standing at a goal set near a wall), it does, braking
    # (approach_deceleration) — walls the move does not come
    # near no longer hold it off (in a room every direction has a notch, and
    # within epsilon of the goal its triangle is shallow and loses to them);
    # 0: off (the paper).
    approach_radius: float = bounded(1.0, low=0.0)
    # [m/s^2] the final approach's braking (ours): it moves at
    # sqrt(2 * this * distance) (at most v_max) where that is faster than eq.
    # (15)'s speed for the goal's own grade, which falls with the distance and
    # lets the robot creep the last half metre for seconds; it still stops at
    # the goal. 0: eq. (15)'s speed (the grade's slow-down within epsilon).
    approach_deceleration: float = bounded(0.5, low=0.0)
    # [m/s] recede (ours): where the capsule stands nearer than d_s to
    # something and its notches (eqs. 4–11) leave no direction at all — near
    # a dense run of returns (a wall) eq. (7) blocks every direction but the
    # one straight away from each return, and together they block all: a
    # robot started or pushed against a wall stood there — it moves at this
    # speed the way that leaves the capsule the most clearance (the goal's
    # way among equals), until a direction opens. Not within
    # rotational.goal_snap_radius of the goal. 0: off (the paper).
    recede_speed: float = bounded(0.1, low=0.0, high="v_max")
    # [m] the straight move each notch stands for (ours): a direction is
    # blocked only by what the capsule, moving this far along it (at most to
    # the goal), comes within D of (fpm_drake.fpm.translational._blocked_arcs);
    # obstacles no such move comes near make no notch. A path's carrot is
    # 1.5 m or more ahead, and the way into a passage is seldom one straight
    # line: for ever (eq. 6), the far side of a passage, a wall beyond the
    # carrot, notched the very direction that led in. While a mover or
    # another robot is in sight, every notch is for ever. 0: for ever (the
    # paper).
    travel: float = bounded(0.5, low=0.0)

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "translational") -> None:
        check_fields(self, prefix)


@dataclass
class RotationalParams:
    """Rotational FPM (paper §3.4–3.5, eqs. 16–20) and the ω law."""

    # false gives Method I (no rotation control, ω = 0).
    enabled: bool = flag(True)
    # α [m], eqs. (16)-(17): normalisation of the range profile; 0 means the
    # sensing range a.
    alpha: float = bounded(0.0, low=0.0)
    # ζ [rad], eq. (19): half-width of the window integral that rejects
    # single-beam noise (10°).
    window_half_width: float = bounded(math.radians(10.0), low=0.0, high=math.pi / 2)
    # ω_max [rad/s]: upper limit of |ω| (§3.5).
    omega_max: float = bounded(1.0, low=0.0, low_inclusive=False)
    # ω_min [rad/s]: lower limit of |ω| while turning.
    omega_min: float = bounded(0.05, low=0.0, high="omega_max")
    # [1/s]: |ω| = clip(gain·|φ_ori|, ω_min, ω_max), our reading of the
    # truncated eq. (20).
    omega_gain: float = bounded(2.0, low=0.0, low_inclusive=False)
    # [rad]: |φ_ori| at or below this gives ω = 0.
    heading_deadband: float = bounded(0.005, low=0.0, high=math.pi)
    # Keep turning toward the previous target while its window integral is
    # within hysteresis·(max h − min h) of the global minimum.
    hysteresis: float = bounded(0.2, low=0.0, high=1.0)
    # [m]: within this goal distance the desired heading is the goal's own
    # heading; beyond twice it, the goal bearing; a linear blend between.
    goal_heading_radius: float = bounded(1.0, low=0.0, low_inclusive=False)
    # Turn the front or the back toward the closest obstacle
    # (docs/design.md §4.2): min(μ_o^r(ψ), μ_o^r(ψ+π)).
    front_back_symmetric: bool = flag(True)
    # [m] within this goal distance the target orientation is the goal's
    # heading itself (ours): the window integral of μ_g^r·μ_o^r would settle a
    # few degrees off it when an obstacle's notch lies within ζ of it.
    goal_snap_radius: float = bounded(0.3, low=0.0)

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "rotational") -> None:
        check_fields(self, prefix)


@dataclass
class OmniWheelParams:
    """Four-omni-wheel X layout (paper §3.6, eq. 23; Fig. 10).

    Wheel i sits at angle β_i = (δ − π/2, π/2 − δ, π/2 + δ, −π/2 − δ) around the
    centre (front-right, front-left, back-left, back-right) at distance R and
    drives tangentially; this is the geometry whose kinematics is eq. (23).

    Attributes:
        gradient_angle: δ [rad], eq. (23). In (0, π/2).
        half_diagonal: R [m], half the distance between diagonal wheels. > 0.
        wheel_radius: [m], converts surface speed to joint speed. > 0.
        max_wheel_speed: [m/s] surface speed limit of each wheel (motor limit);
            saturation scales the whole twist. > 0.
    """

    gradient_angle: float = bounded(math.pi / 8, low=0.0, low_inclusive=False,
                                    high=math.pi / 2, high_inclusive=False)
    half_diagonal: float = bounded(0.38, low=0.0, low_inclusive=False)
    wheel_radius: float = bounded(0.05, low=0.0, low_inclusive=False)
    max_wheel_speed: float = bounded(1.0, low=0.0, low_inclusive=False)

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "wheels") -> None:
        check_fields(self, prefix)

    @property
    def jacobian(self):
        """Eq. (23)'s 4 × 3 matrix (read-only)."""
        return wheel_jacobian(self.gradient_angle, self.half_diagonal)

    @property
    def num_wheels(self) -> int:
        return 4

    def max_body_speed(self) -> float:
        """[m/s] the fastest translation eq. (23) allows: v_max / min(sin δ, cos δ)."""
        return self.max_wheel_speed / min(math.sin(self.gradient_angle),
                                          math.cos(self.gradient_angle))

    def max_turn_rate(self) -> float:
        """[rad/s] the fastest turn in place: v_max / R."""
        return self.max_wheel_speed / self.half_diagonal


@dataclass(frozen=True)
class WheelLayout:
    """Any holonomic wheel layout: three or more omni or mecanum wheels, as
    their Jacobian (:func:`fpm_drake.fpm.kinematics.wheel_rows`), read from a
    robot model (:func:`fpm_drake.robot_model.wheel_layout`).

    Attributes:
        rows: (n, 3) the Jacobian's rows: wheel i's surface speed per unit
            of body twist (v_x, v_y, ω), in the model's wheel order.
        wheel_radius: [m], converts surface speed to joint speed.
        max_wheel_speed: [m/s] surface speed limit of each wheel.
    """

    rows: tuple
    wheel_radius: float
    max_wheel_speed: float

    @functools.cached_property
    def jacobian(self):
        """The (n, 3) Jacobian as a read-only array."""
        matrix = np.array(self.rows, dtype=float)
        matrix.setflags(write=False)
        return matrix

    @property
    def num_wheels(self) -> int:
        return len(self.rows)

    def max_body_speed(self) -> float:
        """[m/s] the fastest translation the wheels allow (any direction)."""
        return max_body_speed(self.jacobian, self.max_wheel_speed)

    def max_turn_rate(self) -> float:
        """[rad/s] the fastest turn in place."""
        return max_turn_rate(self.jacobian, self.max_wheel_speed)


@dataclass
class SafetyParams:
    """The safety governor between the FPM and the wheels (ours, not the paper's;
    see :mod:`fpm_drake.fpm.safety`)."""

    # false passes the FPM's twist through unchanged.
    enabled: bool = flag(True)
    # [m] translation toward anything closer than this to the capsule stops,
    # and so does any rotation that would sweep the capsule closer.
    stop_clearance: float = bounded(0.05, low=0.0)
    # [m] translation toward obstacles slows linearly from here to
    # stop_clearance.
    slow_clearance: float = bounded(0.25, low="stop_clearance", low_inclusive=False)
    # [rad] the beams within this of the direction of motion count as
    # "toward" (60°).
    sector_half_width: float = bounded(1.0471975511965976, low=0.0, low_inclusive=False,
                                       high=math.pi / 2)
    # [s] a scan older than this stops the robot.
    stale_timeout: float = bounded(0.25, low=0.0, low_inclusive=False)
    # Fewer valid beams than this share stops the robot (a blacked-out
    # sensor).
    min_valid_fraction: float = bounded(0.5, low=0.0, high=1.0)

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "safety") -> None:
        check_fields(self, prefix)


@dataclass
class PassageParams:
    """Passage alignment, our extension of the rotational FPM
    (:mod:`fpm_drake.fpm.passage`): turn the capsule before a passage that it
    can take only turned."""

    # false: the paper's rotational FPM alone (the paper's scenarios).
    enabled: bool = flag(True)
    # The narrow outline's mixed grade must beat the current capsule's best by
    # this before the robot starts turning for a passage.
    enter_gain: float = bounded(0.1, low=0.0, low_inclusive=False, high=1.0, high_inclusive=False)
    # [m] clearance beyond d_s sought at the aligned heading.
    margin: float = bounded(0.05, low=0.0, high=1.0)
    # [m] the mode ends when the capsule at the usual heading would clear the
    # passage by d_s plus this (the passage is behind it).
    exit_margin: float = bounded(0.05, low=0.0, high=1.0)
    # [m] while aligned, a heading may come this far inside d_s before the mode
    # gives up.
    slack: float = bounded(0.1, low=0.0, high=1.0)
    # [m] the mode holds until the robot has moved this far since it began
    # (a wavering narrow direction must not switch it on and off).
    min_travel: float = bounded(0.5, low=0.0)
    # Candidate headings searched over the circle (36: every 10°; side-on to
    # the direction exactly too).
    num_headings: int = bounded(36, integer=True, low=MIN_DIRECTIONS, high=MAX_DIRECTIONS)
    # [m] the passage at hand: what the capsule would meet moving this far
    # along the direction (farther obstacles are left to later steps).
    horizon: float = bounded(2.5, low=0.0, low_inclusive=False)

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "passage") -> None:
        check_fields(self, prefix)


@dataclass
class TrackingParams:
    """Moving obstacles (ours, :mod:`fpm_drake.fpm.tracking`): tracks estimated
    from the detections, notches where movers will be, evasion."""

    # false: the paper's FPM, which sees only where obstacles are now.
    enabled: bool = flag(True)
    # [m] a detection further than this (plus max_speed times the time since)
    # from a track's prediction starts a new track.
    gate: float = bounded(0.5, low=0.0, low_inclusive=False)
    # [m/s] no tracked obstacle is taken to move faster.
    max_speed: float = bounded(3.0, low=0.0, low_inclusive=False)
    # Alpha-beta filter position gain.
    alpha: float = bounded(0.3, low=0.0, low_inclusive=False, high=1.0)
    # Alpha-beta filter velocity gain.
    beta: float = bounded(0.05, low=0.0, low_inclusive=False, high=1.0)
    # [s] a track not detected for this long is forgotten (it coasts on its
    # estimate until then, through short occlusions).
    forget_after: float = bounded(0.6, low=0.0, low_inclusive=False)
    # Detections before a track's velocity is used.
    confirm_hits: int = bounded(4, integer=True, low=1, high=1000)
    # [m/s] tracks slower than this are static.
    moving_speed: float = bounded(0.08, low=0.0, low_inclusive=False)
    # [m] neighbouring scan hits closer than this belong to one object.
    cluster_gap: float = bounded(0.3, low=0.0, low_inclusive=False)
    # [m] scan objects larger than this across are structure, not tracked.
    max_blob_size: float = bounded(1.3, low=0.0, low_inclusive=False)
    # [s] a mover's notch is where it will be at its closest approach within
    # this time.
    horizon: float = bounded(3.0, low=0.0, low_inclusive=False)
    # [m] a mover's predicted place is kept this far beyond the capsule's reach
    # plus the mover's radius (nearer, the evasion acts).
    keep_off: float = bounded(0.5, low=0.0)
    # [m] a mover coming head on is taken this much to the robot's left of
    # where it will be, so that it is passed on the right.
    keep_right: float = bounded(0.35, low=0.0)
    # [rad] within this of head on, a mover is oncoming.
    head_on_angle: float = bounded(0.6, low=0.0, high=math.pi / 2)
    # [m] another robot ahead nearer than this is met: the robot keeps right.
    meet_distance: float = bounded(4.0, low=0.0, low_inclusive=False)
    # [m] how far to the right of its target a robot meeting another aims.
    pass_offset: float = bounded(0.6, low=0.0)
    # [m] a robot met too close across the way to pass is made room for: the
    # robot steps to its right until this much beyond d_s is left there.
    room_margin: float = bounded(0.05, low=0.0)
    # Passing another robot it could not pass broadside, the robot turns its
    # long axis along the way, and its notches and its step aside keep this
    # share of d_s (two wide robots side-on pass in a corridor four times
    # their depth; 1 keeps d_s).
    passing_share: float = bounded(0.5, low=0.0, high=1.0, low_inclusive=False)
    # [s] the robot evades a mover predicted to come within evade_margin of the
    # capsule within this time (a last resort: the notches act earlier).
    evade_horizon: float = bounded(1.5, low=0.0, low_inclusive=False)
    # [m] see evade_horizon.
    evade_margin: float = bounded(0.15, low=0.0)
    # [m] an evasive move needs this much clearance to everything else along
    # its direction.
    evade_room: float = bounded(0.6, low=0.0, low_inclusive=False)
    # [m/s] a robot whose sensor fails (frozen or blind) still evades the
    # movers it tracked: each is predicted on at its last velocity, its
    # radius grown by this much per second unseen (the velocity estimate's
    # error).
    blind_growth: float = bounded(0.05, low=0.0)

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "tracking") -> None:
        check_fields(self, prefix)


GUIDANCE_MODES = ("none", "known", "sensed")
GUIDANCE_PLANNERS = ("se2", "grid")


@dataclass
class GuidanceParams:
    """Path guidance (ours, :mod:`fpm_drake.fpm.planner`): a shortest path on an
    occupancy grid, and a carrot point on it as the goal of both FPM halves."""

    # none (the FPM heads for the goal itself: the paper) | known (a map of the
    # scenario's static obstacles) | sensed (a map built from the robot's own
    # range scans, the realistic default for unknown worlds).
    mode: str = bounded("sensed", choices=GUIDANCE_MODES)
    # [m] the grid's cell size (coarser if the map would exceed max_cells).
    resolution: float = bounded(0.1, low=0.0, low_inclusive=False, high=1.0)
    # [m] the map covers start, goal and waypoints with this margin (room for
    # detours round what blocks the direct way); a sensed map grows to keep this
    # margin beyond what the robot sees once it sees near the map's edge.
    map_margin: float = bounded(6.0, low=0.0, low_inclusive=False)
    # The largest number of grid cells (also for a sensed map that grows).
    max_cells: int = bounded(250_000, integer=True, low=100, high=4_000_000)
    # [m] the carrot lies this far along the path ahead of the robot.
    lookahead: float = bounded(1.5, low=0.0, low_inclusive=False)
    # [s] the path is replanned this often, and at once when it is blocked.
    replan_period: float = bounded(1.0, low=0.0, low_inclusive=False)
    # A cell at the narrowest passable clearance costs 1 + this times its
    # length (linear down to 1 where the capsule passes without turning):
    # wide passages are preferred unless the detour is long.
    clearance_weight: float = bounded(0.5, low=0.0)
    # [s] with no progress along the path for this long, the place where the
    # robot is held is penalised and the path replanned (a replan that makes
    # the path longer or shorter where the robot stands is neither progress nor
    # a lack of it).
    stuck_time: float = bounded(6.0, low=0.0, low_inclusive=False)
    # [m] the progress along the path that counts.
    stuck_progress: float = bounded(0.25, low=0.0, low_inclusive=False)
    # [s] how often the sensed map takes in a scan.
    map_period: float = bounded(0.2, low=0.0, low_inclusive=False)
    # true: where the map constrains the capsule's heading along the path (a
    # corner of narrow corridors), the heading follows a plan of the headings
    # that keep d_s there (fpm_drake.fpm.heading_plan); passage alignment keeps
    # its own target where the plan admits it. Needs rotation control and a
    # capsule with a narrow side; independent of passage.enabled.
    heading_plan: bool = flag(True)
    # se2 (a path of poses for the capsule, translation and rotation planned
    # together, fpm_drake.fpm.se2; the carrot and the planned heading follow
    # it) | grid (a 2-D path on the map and, with heading_plan, headings along
    # it). se2 needs what the heading plan needs; without it, grid. se2
    # reaches the 38 SE(2) worlds (grid 20) and every world of the random
    # suite (as grid); it is slower where grid already gets through (office
    # floors, dense clutter; BENCHMARKS.md).
    planner: str = bounded("se2", choices=GUIDANCE_PLANNERS)
    # [m] where the pose path (planner: se2) keeps less than d_s from the
    # robot up to the carrot, the translational notches (eqs. 4-11) keep what
    # the path keeps less this (its map's accuracy), at least d_s/2: a
    # passage the plan takes with less than d_s no longer notches the way
    # through it (fpm_drake.fpm.step.notch_safety_distance); negative: off,
    # d_s everywhere.
    plan_clearance_margin: float = bounded(0.05, low=-1.0)

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "guidance") -> None:
        check_fields(self, prefix)


METHODS = ("capsule", "circle")
"""Method II (the paper's capsule with rotation control) and Method I (circle)."""

METHOD_I_CIRCLE_RADIUS = 0.6
"""Method I's circle radius [m] (paper §4.2)."""


@dataclass
class ControllerParams:
    """FPM settings of one robot, all but its capsule: the scenario's
    ``controller`` block. The defaults are the paper's §4 values where it
    gives them."""

    # N, the directions of the grid over [-pi, pi) (and the range sensor's
    # beams).
    num_directions: int = bounded(360, integer=True, low=MIN_DIRECTIONS, high=MAX_DIRECTIONS)
    # [s] period of the controllers' discrete update (20 Hz; the paper implies
    # a camera rate).
    control_period: float = bounded(0.05, low=MIN_CONTROL_PERIOD, high=MAX_CONTROL_PERIOD)
    # Translational FPM, eqs. (4)-(15).
    translational: TranslationalParams = field(default_factory=TranslationalParams)
    # Rotational FPM, eqs. (16)-(20), and the omega law.
    rotational: RotationalParams = field(default_factory=RotationalParams)
    # The safety governor between the FPM and the wheels (ours).
    safety: SafetyParams = field(default_factory=SafetyParams)
    # Passage alignment (ours): turn the capsule before a passage it can take
    # only turned.
    passage: PassageParams = field(default_factory=PassageParams)
    # Path guidance (ours): a shortest path on a map and a carrot on it as the
    # FPM's goal.
    guidance: GuidanceParams = field(default_factory=GuidanceParams)
    # Moving obstacles (ours): tracks from the detections, notches where movers
    # will be, evasion.
    tracking: TrackingParams = field(default_factory=TrackingParams)

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "") -> None:
        dot = f"{prefix}." if prefix else ""
        check_fields(self, prefix)
        for name in ("translational", "rotational", "safety", "passage", "guidance",
                     "tracking"):
            getattr(self, name).validate(f"{dot}{name}")


@dataclass
class FpmParams(ControllerParams):
    """Everything one FPM decision needs: the controller settings and the
    robot's capsule case (§2; Method I uses a circle, CL = CR = 0)."""

    capsule: Capsule = field(default_factory=Capsule)

    def validate(self, prefix: str = "") -> None:
        self.capsule.validate(f"{prefix}.capsule" if prefix else "capsule")
        super().validate(prefix)

    @classmethod
    def of(cls, controller: ControllerParams, capsule: Capsule) -> "FpmParams":
        """The controller settings ``controller`` for a robot with ``capsule``."""
        return cls(capsule=capsule, **{f.name: getattr(controller, f.name)
                                       for f in dataclasses.fields(ControllerParams)})

    @property
    def alpha(self) -> float:
        """α of eq. (17): the configured value, or the sensing range a if 0."""
        return self.rotational.alpha or self.translational.sensing_range


def method_params(method: str, base: FpmParams | None = None) -> FpmParams:
    """Parameters of the paper's Method I ("circle") or II ("capsule").

    Method I is Method II's machinery with a circle of radius 0.6 m and no
    rotation control (paper §4.2; docs/design.md §3.7): a parameter set, not a second
    code path. ``base`` supplies everything else (defaults: the paper's §4).
    """
    require_choice("method", method, METHODS)
    base = base if base is not None else FpmParams()
    if method == "capsule":
        return dataclasses.replace(base)
    return dataclasses.replace(
        base,
        capsule=Capsule.circle(METHOD_I_CIRCLE_RADIUS),
        rotational=dataclasses.replace(base.rotational, enabled=False),
        passage=dataclasses.replace(base.passage, enabled=False),
    )
