"""The wheel drive as Drake systems: wheel motors with a first-order lag
and a seized or free-rolling wheel (plant mode), and the kinematic base that
integrates the commanded twist (kinematic mode)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    FramePoseVector,
)
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import LinearSystem, Saturation

from fpm_drake.fpm.kinematics import (
    TrackingLaw,
    forward_kinematics,
    integrate_body_twist,
    passive_wheel_speed,
    tracking_force,
)
from fpm_drake.fpm.parameters import OmniWheelParams
from fpm_drake.robot_model import (
    RobotModel,
)


def make_pose_vector():
    """A model value for a ``FramePoseVector`` output port."""
    return AbstractValue.Make(FramePoseVector())


def _robot_mass_and_inertia(plant, model: RobotModel) -> tuple[float, float]:
    """Total mass [kg] and yaw inertia about the chassis origin [kg m²]."""
    context = plant.CreateDefaultContext()
    bodies = [body.index() for body in model.bodies()]
    spatial = plant.CalcSpatialInertia(context, model.chassis.body_frame(), bodies)
    return spatial.get_mass(), spatial.CalcRotationalInertia().get_moments()[2]


def _forward_matrix(wheels: OmniWheelParams) -> np.ndarray:
    """The 3 × n least-squares inverse of the wheel Jacobian (forward kinematics)."""
    return forward_kinematics(np.eye(wheels.num_wheels), wheels.jacobian).T


def add_wheel_motors(builder, name: str, wheels: OmniWheelParams, drive, time_step: float):
    """The wheel-motor model as Drake primitives: the command clamped to the
    speed limit (``Saturation``), then an exactly discretised first-order lag
    (a discrete ``LinearSystem``, x ← a·x + (1 − a)·u with a = e^{−Δt/τ}).

    The same model as :func:`fpm_drake.fpm.kinematics.motor_response`, in C++
    so that it costs nothing per step. Returns (input port, output port): the
    wheel-speed command in, the motors' actual speeds out [m/s].
    """
    n = wheels.num_wheels
    limit = np.full(n, wheels.max_wheel_speed)
    clamp = builder.AddNamedSystem(f"{name}_motor_limits", Saturation(-limit, limit))
    tau = drive.motor_time_constant
    a = math.exp(-time_step / tau) if tau > 0.0 else 0.0
    lag = builder.AddNamedSystem(f"{name}_motors", LinearSystem(
        A=a * np.eye(n), B=(1.0 - a) * np.eye(n), C=np.eye(n), D=np.zeros((n, n)),
        time_period=time_step))
    builder.Connect(clamp.get_output_port(), lag.get_input_port())
    if drive.failed_wheel == 0:
        return clamp.get_input_port(), lag.get_output_port()
    fault = builder.AddNamedSystem(f"{name}_wheel_fault", WheelFault(
        wheels, drive.failed_wheel - 1, drive.failure_time, drive.failure_mode))
    builder.Connect(lag.get_output_port(), fault.get_input_port())
    return clamp.get_input_port(), fault.get_output_port()


class WheelFault(LeafSystem):
    """An injected wheel failure between the motors and the base.

    .. pydrake_system::

        name: WheelFault
        input_ports:
        - motor_speeds
        output_ports:
        - wheel_speeds

    From ``failure_time`` on, wheel ``failed`` (0-based) either rolls freely
    ("free": its speed is what the other wheels impose,
    :func:`fpm_drake.fpm.kinematics.passive_wheel_speed`) or is seized ("locked":
    speed 0, and the base follows the least-squares twist of all the wheels). The
    output is what the wheels actually do — the base follows it and the
    encoders report it.
    """

    def __init__(self, wheels: OmniWheelParams, failed: int, failure_time: float, mode: str):
        super().__init__()
        self._wheels, self._failed, self._time, self._mode = wheels, failed, failure_time, mode
        self.DeclareVectorInputPort("motor_speeds", wheels.num_wheels)
        self.DeclareVectorOutputPort("wheel_speeds", wheels.num_wheels, self._calc)

    def _calc(self, context, output):
        speeds = np.array(self.get_input_port().Eval(context))
        if context.get_time() >= self._time:
            speeds[self._failed] = (0.0 if self._mode == "locked" else passive_wheel_speed(
                speeds, self._failed, self._wheels.jacobian))
        output.SetFromVector(speeds)


class OmniBaseDrive(LeafSystem):
    """Motor speeds → base twist → velocity-tracking force on the plant.

    .. pydrake_system::

        name: OmniBaseDrive
        input_ports:
        - wheel_speeds
        - plant_state
        output_ports:
        - generalized_force

    The force is :func:`fpm_drake.fpm.kinematics.tracking_force`'s
    velocity-tracking law (the twist of the motors' speeds followed with
    ``M·((v_des − v)/τ + ω × v_des)`` and ``I/τ·(ω_des − ω)``, both limited;
    the wheel joints spun at the motor speeds) over a ``TrackingLaw`` read
    from the plant and the drive's config once. With no friction on the
    joints the tracking error vanishes in steady state.

    Inputs: ``wheel_speeds`` (n, the motors' speeds), ``plant_state``.
    Output: ``generalized_force`` (the plant's nv).
    """

    def __init__(self, plant, model: RobotModel, wheels: OmniWheelParams, drive):
        super().__init__()
        nq = plant.num_positions()
        base = model.base_joint
        wheel_v = [j.velocity_start() for j in model.wheel_joints]
        mass, inertia = _robot_mass_and_inertia(plant, model)
        wheel_body = model.wheel_joints[0].child_body()
        wheel_inertia = wheel_body.default_rotational_inertia().get_moments()[2]
        tau = drive.tracking_time_constant
        self._law = TrackingLaw(
            forward=tuple(map(tuple, _forward_matrix(wheels).tolist())),
            theta_index=base.position_start() + 2, velocity_index=nq + base.velocity_start(),
            force_index=base.velocity_start(),
            wheel_indices=tuple((v, nq + v) for v in wheel_v),
            num_velocities=plant.num_velocities(), mass=float(mass), inertia=float(inertia),
            time_constant=tau, max_force=drive.max_force, max_torque=drive.max_torque,
            wheel_gain=float(wheel_inertia / tau), wheel_radius=wheels.wheel_radius)
        self.wheel_speeds_input = self.DeclareVectorInputPort("wheel_speeds", wheels.num_wheels)
        self.state_input = self.DeclareVectorInputPort(
            "plant_state", plant.num_positions() + plant.num_velocities())
        self.force_output = self.DeclareVectorOutputPort(
            "generalized_force", plant.num_velocities(), self._calc_force)

    def _calc_force(self, context, output):
        output.SetFromVector(tracking_force(self._law, self.state_input.Eval(context),
                                            self.wheel_speeds_input.Eval(context)))


class KinematicOmniBase(LeafSystem):
    """The base without dynamics: the motors' speeds → body twist (forward
    kinematics) → the pose, integrated exactly over each step (constant body
    twist, :func:`fpm_drake.fpm.kinematics.integrate_body_twist`).

    .. pydrake_system::

        name: KinematicOmniBase
        input_ports:
        - wheel_speeds
        output_ports:
        - robot_state
        - positions

    Input: ``wheel_speeds`` (n, the motors' speeds). Outputs: ``robot_state``
    [x, y, θ, v_x, v_y, ω] (world frame) and ``positions`` (x, y, θ and the
    n wheel angles, for ``MultibodyPositionToGeometryPose``).
    """

    def __init__(self, wheels: OmniWheelParams, time_step: float, start):
        super().__init__()
        self._wheels = wheels
        self._dt = time_step
        self._forward = _forward_matrix(wheels)
        initial = np.zeros(3 + wheels.num_wheels)
        initial[:3] = start
        self._state = self.DeclareDiscreteState(initial)  # pose, wheel angles
        self.wheel_speeds_input = self.DeclareVectorInputPort("wheel_speeds", wheels.num_wheels)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.robot_state_output = self.DeclareVectorOutputPort(
            "robot_state", 6, self._calc_robot_state)
        self.positions_output = self.DeclareStateOutputPort("positions", self._state)

    def set_pose(self, context, pose, wheel_angles) -> None:
        """Sets the base's state in ``context``: pose (x, y, θ), the wheel angles."""
        context.get_mutable_discrete_state(self._state).SetFromVector(
            np.concatenate([np.asarray(pose, float), np.asarray(wheel_angles, float)]))

    def _update(self, context, discrete_state):
        state = context.get_discrete_state_vector().value()
        motors = self.wheel_speeds_input.Eval(context)
        pose = integrate_body_twist(state[:3].tolist(), (self._forward @ motors).tolist(),
                                    self._dt)
        discrete_state.set_value(self._state, np.concatenate(
            [pose, state[3:] + motors * (self._dt / self._wheels.wheel_radius)]))

    def _calc_robot_state(self, context, output):
        x, y, theta = context.get_discrete_state_vector().value()[:3].tolist()
        v_x, v_y, omega = (self._forward @ self.wheel_speeds_input.Eval(context)).tolist()
        c, s = math.cos(theta), math.sin(theta)
        output.SetFromVector([x, y, theta, c * v_x - s * v_y, s * v_x + c * v_y, omega])


class PositionsAssembler(LeafSystem):
    """Writes each robot's positions into the plant's full q vector; every
    other position (a free body, a joint no robot owns) stays at the plant's
    default.

    .. pydrake_system::

        name: PositionsAssembler
        input_ports:
        - positions_0
        - ...
        output_ports:
        - positions
    """

    def __init__(self, default_positions, index_sets):
        super().__init__()
        self._default = np.array(default_positions, dtype=float)
        self._index_sets = [np.asarray(indices) for indices in index_sets]
        self._inputs = [self.DeclareVectorInputPort(f"positions_{i}", len(indices))
                        for i, indices in enumerate(self._index_sets)]
        self.DeclareVectorOutputPort("positions", len(self._default), self._calc)

    def _calc(self, context, output):
        q = self._default.copy()
        for port, indices in zip(self._inputs, self._index_sets):
            q[indices] = port.Eval(context)
        output.SetFromVector(q)
