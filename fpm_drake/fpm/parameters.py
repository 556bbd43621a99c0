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
import math
from dataclasses import dataclass, field

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.directions import MAX_DIRECTIONS, MIN_DIRECTIONS
from fpm_drake.fpm.validation import (
    require_choice,
    require_integer,
    require_range,
)

MAX_SENSING_RANGE = 50.0
"""[m] the longest sensing range accepted: every beam is sampled along its
length for the sensed map, so memory grows with it."""


@dataclass
class TranslationalParams:
    """Translational FPM (paper §3.2–3.3, eqs. 4–15)."""

    # a [m], eq. (8): obstacles at or beyond it get no PMF; also the range
    # sensor's maximum range. > 0, at most 50 (the map sampling grows with it).
    sensing_range: float = 4.0
    # d_s [m], eq. (9): extra clearance kept to obstacles. >= 0.
    safety_distance: float = 0.3
    # ε [m], eq. (12): below this goal distance the goal PMF's height
    # g_a = ‖r_rg‖/ε shrinks, so the robot slows to a stop. > 0.
    epsilon: float = 1.0
    # η, eq. (13): g_b = η·g_a, the goal PMF's grade opposite the goal. In [0, 1).
    eta: float = 0.2
    # v_max [m/s], eq. (15). > 0.
    v_max: float = 0.5
    # v_min [m/s], eq. (15). In [0, v_max].
    v_min: float = 0.0
    # Keep moving near the previous direction while its grade is at least
    # (1 − hysteresis) of the best (translational.defuzzify): the robot commits
    # to one side of an obstacle instead of alternating (0 in the paper's
    # scenarios, whose Method I then stays in front of the columns). In [0, 1].
    hysteresis: float = 0.1
    # [m] final approach (ours): within this goal distance, when the capsule
    # can move straight to the goal keeping d_s (or what it keeps already, or
    # what it keeps standing at a goal set near a wall), it does, at eq.
    # (15)'s speed for the goal's own grade — walls the move does not come
    # near no longer hold it off (in a room every direction has a notch, and
    # within epsilon of the goal its triangle is shallow and loses to them);
    # 0: off (the paper). >= 0.
    approach_radius: float = 1.0
    # [m/s] recede (ours): where the capsule stands nearer than d_s to
    # something and its notches (eqs. 4–11) leave no direction at all — near
    # a dense run of returns (a wall) eq. (7) blocks every direction but the
    # one straight away from each return, and together they block all: a
    # robot started or pushed against a wall stood there — it moves at this
    # speed the way that leaves the capsule the most clearance (the goal's
    # way among equals), until a direction opens. Not within
    # rotational.goal_snap_radius of the goal. 0: off (the paper). In [0, v_max].
    recede_speed: float = 0.1
    # [m] the straight move each notch stands for (ours): a direction is
    # blocked only by what the capsule, moving this far along it (at most to
    # the goal), comes within D of (fpm_drake.fpm.translational._blocked_arcs);
    # obstacles no such move comes near make no notch. A path's carrot is
    # 1.5 m or more ahead, and the way into a passage is seldom one straight
    # line: for ever (eq. 6), the far side of a passage, a wall beyond the
    # carrot, notched the very direction that led in. While a mover or
    # another robot is in sight, every notch is for ever. 0: for ever (the
    # paper). >= 0.
    travel: float = 0.5

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "translational") -> None:
        require_range(f"{prefix}.sensing_range", self.sensing_range, low=0.0, low_inclusive=False,
                      high=MAX_SENSING_RANGE)
        require_range(f"{prefix}.safety_distance", self.safety_distance, low=0.0)
        require_range(f"{prefix}.epsilon", self.epsilon, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.eta", self.eta, low=0.0, high=1.0, high_inclusive=False)
        require_range(f"{prefix}.v_max", self.v_max, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.v_min", self.v_min, low=0.0, high=self.v_max)
        require_range(f"{prefix}.hysteresis", self.hysteresis, low=0.0, high=1.0)
        require_range(f"{prefix}.approach_radius", self.approach_radius, low=0.0)
        require_range(f"{prefix}.recede_speed", self.recede_speed, low=0.0, high=self.v_max)
        require_range(f"{prefix}.travel", self.travel, low=0.0)


@dataclass
class RotationalParams:
    """Rotational FPM (paper §3.4–3.5, eqs. 16–20) and the ω law."""

    # false gives Method I (no rotation control, ω = 0).
    enabled: bool = True
    # α [m], eqs. (16)-(17): normalisation of the range profile; 0 means the
    # sensing range a. >= 0.
    alpha: float = 0.0
    # ζ [rad], eq. (19): half-width of the window integral that rejects
    # single-beam noise (10°). In [0, π/2].
    window_half_width: float = math.radians(10.0)
    # ω_max [rad/s]: upper limit of |ω| (§3.5). > 0.
    omega_max: float = 1.0
    # ω_min [rad/s]: lower limit of |ω| while turning. In [0, omega_max].
    omega_min: float = 0.05
    # [1/s]: |ω| = clip(gain·|φ_ori|, ω_min, ω_max), our reading of the
    # truncated eq. (20). > 0.
    omega_gain: float = 2.0
    # [rad]: |φ_ori| at or below this gives ω = 0. In [0, π].
    heading_deadband: float = 0.005
    # Keep turning toward the previous target while its window integral is
    # within hysteresis·(max h − min h) of the global minimum. In [0, 1].
    hysteresis: float = 0.2
    # [m]: within this goal distance the desired heading is the goal's own
    # heading; beyond twice it, the goal bearing; a linear blend between. > 0.
    goal_heading_radius: float = 1.0
    # Turn the front or the back toward the closest obstacle
    # (docs/design.md §4.2): min(μ_o^r(ψ), μ_o^r(ψ+π)).
    front_back_symmetric: bool = True
    # [m] within this goal distance the target orientation is the goal's
    # heading itself (ours): the window integral of μ_g^r·μ_o^r would settle a
    # few degrees off it when an obstacle's notch lies within ζ of it. >= 0.
    goal_snap_radius: float = 0.3

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "rotational") -> None:
        require_choice(f"{prefix}.enabled", self.enabled, (True, False))
        require_range(f"{prefix}.alpha", self.alpha, low=0.0)
        require_range(f"{prefix}.window_half_width", self.window_half_width, low=0.0,
                      high=math.pi / 2)
        require_range(f"{prefix}.omega_max", self.omega_max, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.omega_min", self.omega_min, low=0.0, high=self.omega_max)
        require_range(f"{prefix}.omega_gain", self.omega_gain, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.heading_deadband", self.heading_deadband, low=0.0,
                      high=math.pi)
        require_range(f"{prefix}.hysteresis", self.hysteresis, low=0.0, high=1.0)
        require_range(f"{prefix}.goal_heading_radius", self.goal_heading_radius, low=0.0,
                      low_inclusive=False)
        require_choice(f"{prefix}.front_back_symmetric", self.front_back_symmetric,
                       (True, False))
        require_range(f"{prefix}.goal_snap_radius", self.goal_snap_radius, low=0.0)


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

    gradient_angle: float = math.pi / 8
    half_diagonal: float = 0.38
    wheel_radius: float = 0.05
    max_wheel_speed: float = 1.0

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "wheels") -> None:
        require_range(f"{prefix}.gradient_angle", self.gradient_angle, low=0.0,
                      high=math.pi / 2, low_inclusive=False, high_inclusive=False)
        require_range(f"{prefix}.half_diagonal", self.half_diagonal, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.wheel_radius", self.wheel_radius, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.max_wheel_speed", self.max_wheel_speed, low=0.0,
                      low_inclusive=False)


@dataclass
class SafetyParams:
    """The safety governor between the FPM and the wheels (ours, not the paper's;
    see :mod:`fpm_drake.fpm.safety`)."""

    # false passes the FPM's twist through unchanged.
    enabled: bool = True
    # [m] translation toward anything closer than this to the capsule stops,
    # and so does any rotation that would sweep the capsule closer. >= 0.
    stop_clearance: float = 0.05
    # [m] translation toward obstacles slows linearly from here to
    # stop_clearance. > stop_clearance.
    slow_clearance: float = 0.25
    # [rad] the beams within this of the direction of motion count as
    # "toward" (60°). In (0, π/2].
    sector_half_width: float = 1.0471975511965976
    # [s] a scan older than this stops the robot. > 0.
    stale_timeout: float = 0.25
    # Fewer valid beams than this share stops the robot (a blacked-out
    # sensor). In [0, 1].
    min_valid_fraction: float = 0.5

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "safety") -> None:
        require_choice(f"{prefix}.enabled", self.enabled, (True, False))
        require_range(f"{prefix}.stop_clearance", self.stop_clearance, low=0.0)
        require_range(f"{prefix}.slow_clearance", self.slow_clearance, low=self.stop_clearance,
                      low_inclusive=False)
        require_range(f"{prefix}.sector_half_width", self.sector_half_width, low=0.0,
                      high=math.pi / 2, low_inclusive=False)
        require_range(f"{prefix}.stale_timeout", self.stale_timeout, low=0.0,
                      low_inclusive=False)
        require_range(f"{prefix}.min_valid_fraction", self.min_valid_fraction, low=0.0, high=1.0)


@dataclass
class PassageParams:
    """Passage alignment, our extension of the rotational FPM
    (:mod:`fpm_drake.fpm.passage`): turn the capsule before a passage that it
    can take only turned."""

    # false: the paper's rotational FPM alone (the paper's scenarios).
    enabled: bool = True
    # The narrow outline's mixed grade must beat the current capsule's best by
    # this before the robot starts turning for a passage. In (0, 1).
    enter_gain: float = 0.1
    # [m] clearance beyond d_s sought at the aligned heading. >= 0.
    margin: float = 0.05
    # [m] the mode ends when the capsule at the usual heading would clear the
    # passage by d_s plus this (the passage is behind it). >= 0.
    exit_margin: float = 0.05
    # [m] while aligned, a heading may come this far inside d_s before the mode
    # gives up. >= 0.
    slack: float = 0.1
    # [m] the mode holds until the robot has moved this far since it began
    # (a wavering narrow direction must not switch it on and off). >= 0.
    min_travel: float = 0.5
    # Candidate headings searched over the circle (36: every 10°; side-on to
    # the direction exactly too). Integer >= 36.
    num_headings: int = 36
    # [m] the passage at hand: what the capsule would meet moving this far
    # along the direction (farther obstacles are left to later steps). > 0.
    horizon: float = 2.5

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "passage") -> None:
        require_choice(f"{prefix}.enabled", self.enabled, (True, False))
        require_range(f"{prefix}.enter_gain", self.enter_gain, low=0.0, high=1.0,
                      low_inclusive=False, high_inclusive=False)
        require_range(f"{prefix}.margin", self.margin, low=0.0, high=1.0)
        require_range(f"{prefix}.exit_margin", self.exit_margin, low=0.0, high=1.0)
        require_range(f"{prefix}.slack", self.slack, low=0.0, high=1.0)
        require_range(f"{prefix}.min_travel", self.min_travel, low=0.0)
        require_range(f"{prefix}.horizon", self.horizon, low=0.0, low_inclusive=False)
        require_integer(f"{prefix}.num_headings", self.num_headings, low=MIN_DIRECTIONS,
                        high=3600)


@dataclass
class TrackingParams:
    """Moving obstacles (ours, :mod:`fpm_drake.fpm.tracking`): tracks estimated
    from the detections, notches where movers will be, evasion."""

    # false: the paper's FPM, which sees only where obstacles are now.
    enabled: bool = True
    # [m] a detection further than this (plus max_speed times the time since)
    # from a track's prediction starts a new track. > 0.
    gate: float = 0.5
    # [m/s] no tracked obstacle is taken to move faster. > 0.
    max_speed: float = 3.0
    # Alpha-beta filter position gain. In (0, 1].
    alpha: float = 0.3
    # Alpha-beta filter velocity gain. In (0, 1].
    beta: float = 0.05
    # [s] a track not detected for this long is forgotten (it coasts on its
    # estimate until then, through short occlusions). > 0.
    forget_after: float = 0.6
    # Detections before a track's velocity is used. Integer >= 1.
    confirm_hits: int = 4
    # [m/s] tracks slower than this are static. > 0.
    moving_speed: float = 0.08
    # [m] neighbouring scan hits closer than this belong to one object. > 0.
    cluster_gap: float = 0.3
    # [m] scan objects larger than this across are structure, not tracked. > 0.
    max_blob_size: float = 1.3
    # [s] a mover's notch is where it will be at its closest approach within
    # this time. > 0.
    horizon: float = 3.0
    # [m] a mover's predicted place is kept this far beyond the capsule's reach
    # plus the mover's radius (nearer, the evasion acts). >= 0.
    keep_off: float = 0.5
    # [m] a mover coming head on is taken this much to the robot's left of
    # where it will be, so that it is passed on the right. >= 0.
    keep_right: float = 0.35
    # [rad] within this of head on, a mover is oncoming. In [0, π/2].
    head_on_angle: float = 0.6
    # [m] another robot ahead nearer than this is met: the robot keeps right. > 0.
    meet_distance: float = 4.0
    # [m] how far to the right of its target a robot meeting another aims. >= 0.
    pass_offset: float = 0.6
    # [m] a robot met too close across the way to pass is made room for: the
    # robot steps to its right until this much beyond d_s is left there. >= 0.
    room_margin: float = 0.05
    # [s] the robot evades a mover predicted to come within evade_margin of the
    # capsule within this time (a last resort: the notches act earlier). > 0.
    evade_horizon: float = 1.5
    # [m] see evade_horizon. >= 0.
    evade_margin: float = 0.15
    # [m] an evasive move needs this much clearance to everything else along
    # its direction. > 0.
    evade_room: float = 0.6
    # [m/s] a robot whose sensor fails (frozen or blind) still evades the
    # movers it tracked: each is predicted on at its last velocity, its
    # radius grown by this much per second unseen (the velocity estimate's
    # error). >= 0.
    blind_growth: float = 0.05

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "tracking") -> None:
        require_choice(f"{prefix}.enabled", self.enabled, (True, False))
        for key in ("gate", "max_speed", "forget_after", "moving_speed", "cluster_gap",
                    "max_blob_size", "horizon", "meet_distance", "evade_horizon", "evade_room"):
            require_range(f"{prefix}.{key}", getattr(self, key), low=0.0, low_inclusive=False)
        for key in ("alpha", "beta"):
            require_range(f"{prefix}.{key}", getattr(self, key), low=0.0, high=1.0,
                          low_inclusive=False)
        require_integer(f"{prefix}.confirm_hits", self.confirm_hits, low=1, high=1000)
        require_range(f"{prefix}.keep_right", self.keep_right, low=0.0)
        require_range(f"{prefix}.keep_off", self.keep_off, low=0.0)
        require_range(f"{prefix}.pass_offset", self.pass_offset, low=0.0)
        require_range(f"{prefix}.room_margin", self.room_margin, low=0.0)
        require_range(f"{prefix}.head_on_angle", self.head_on_angle, low=0.0, high=math.pi / 2)
        require_range(f"{prefix}.evade_margin", self.evade_margin, low=0.0)
        require_range(f"{prefix}.blind_growth", self.blind_growth, low=0.0)


GUIDANCE_MODES = ("none", "known", "sensed")


@dataclass
class GuidanceParams:
    """Path guidance (ours, :mod:`fpm_drake.fpm.planner`): a shortest path on an
    occupancy grid, and a carrot point on it as the goal of both FPM halves."""

    # none (the FPM heads for the goal itself: the paper) | known (a map of the
    # scenario's static obstacles) | sensed (a map built from the robot's own
    # range scans, the realistic default for unknown worlds).
    mode: str = "sensed"
    # [m] the grid's cell size (coarser if the map would exceed max_cells). In (0, 1].
    resolution: float = 0.1
    # [m] the map covers start, goal and waypoints with this margin (room for
    # detours round what blocks the direct way); a sensed map grows to keep this
    # margin beyond what the robot sees once it sees near the map's edge. > 0.
    map_margin: float = 6.0
    # The largest number of grid cells (also for a sensed map that grows). Integer in
    # [100, 4000000].
    max_cells: int = 250_000
    # [m] the carrot lies this far along the path ahead of the robot. > 0.
    lookahead: float = 1.5
    # [s] the path is replanned this often, and at once when it is blocked. > 0.
    replan_period: float = 1.0
    # A cell at the narrowest passable clearance costs 1 + this times its
    # length (linear down to 1 where the capsule passes without turning):
    # wide passages are preferred unless the detour is long. >= 0.
    clearance_weight: float = 0.5
    # [s] with no progress along the path for this long, the place where the
    # robot is held is penalised and the path replanned (a replan that makes
    # the path longer or shorter where the robot stands is neither progress nor
    # a lack of it). > 0.
    stuck_time: float = 6.0
    # [m] the progress along the path that counts. > 0.
    stuck_progress: float = 0.25
    # [s] how often the sensed map takes in a scan. > 0.
    map_period: float = 0.2
    # true: where the map constrains the capsule's heading along the path (a
    # corner of narrow corridors), the heading follows a plan of the headings
    # that keep d_s there (fpm_drake.fpm.heading_plan); passage alignment keeps
    # its own target where the plan admits it. Needs rotation control and a
    # capsule with a narrow side; independent of passage.enabled.
    heading_plan: bool = True

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "guidance") -> None:
        require_choice(f"{prefix}.mode", self.mode, GUIDANCE_MODES)
        require_choice(f"{prefix}.heading_plan", self.heading_plan, (True, False))
        require_range(f"{prefix}.resolution", self.resolution, low=0.0, high=1.0,
                      low_inclusive=False)
        require_range(f"{prefix}.map_margin", self.map_margin, low=0.0, low_inclusive=False)
        require_integer(f"{prefix}.max_cells", self.max_cells, low=100, high=4_000_000)
        for key in ("lookahead", "replan_period", "stuck_time", "stuck_progress",
                    "map_period"):
            require_range(f"{prefix}.{key}", getattr(self, key), low=0.0, low_inclusive=False)
        require_range(f"{prefix}.clearance_weight", self.clearance_weight, low=0.0)


METHODS = ("capsule", "circle")
"""Method II (the paper's capsule with rotation control) and Method I (circle)."""

METHOD_I_CIRCLE_RADIUS = 0.6
"""Method I's circle radius [m] (paper §4.2)."""


@dataclass
class FpmParams:
    """Everything one FPM decision needs.

    Attributes:
        capsule: the capsule case (§2); Method I uses a circle (CL = CR = 0).
        num_directions: N, directions of the grid over [-π, π). In [36, 3600].
        translational: eqs. 4–15.
        rotational: eqs. 16–20.
        control_period: [s] period of the controllers' discrete update (the
            paper implies a camera rate; 20 Hz by default). > 0.
        safety: the safety governor.
        passage: passage alignment (ours).
        tracking: moving obstacles (ours).
    """

    capsule: Capsule = field(default_factory=Capsule)
    num_directions: int = 360
    translational: TranslationalParams = field(default_factory=TranslationalParams)
    rotational: RotationalParams = field(default_factory=RotationalParams)
    control_period: float = 0.05
    safety: SafetyParams = field(default_factory=SafetyParams)
    passage: PassageParams = field(default_factory=PassageParams)
    tracking: TrackingParams = field(default_factory=TrackingParams)

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        self.capsule.validate("capsule")
        require_integer("num_directions", self.num_directions, low=MIN_DIRECTIONS,
                        high=MAX_DIRECTIONS)
        self.translational.validate("translational")
        self.rotational.validate("rotational")
        require_range("control_period", self.control_period, low=0.0, low_inclusive=False)
        self.safety.validate("safety")
        self.passage.validate("passage")
        self.tracking.validate("tracking")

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
