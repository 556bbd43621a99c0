"""The simulated world: a MultibodyPlant with the robots and the obstacles, and the
systems that move them.

- :mod:`.contact` — contact properties and colours of the obstacles;
- :mod:`.builder` — :func:`add_world` (plant, robots, obstacles), :func:`add_robot_hardware`
  (a robot's motors, base and sensors), :func:`make_world` (both, as one Diagram) and the
  free space check;
- :mod:`.drive` — the omni-wheel drive systems: wheel motors with a first-order lag and
  faults (plant mode), the kinematic base (kinematic mode);
- :mod:`.movers` — moving obstacles on straight lines.
"""

from fpm_drake.world.builder import (
    FLOOR_COLOUR,
    RobotHardware,
    RobotSetup,
    World,
    WorldRobot,
    add_plant_drive,
    add_robot_hardware,
    add_robot_sensors,
    add_world,
    check_free_space,
    connect_bases,
    make_world,
    robot_setups,
    world_robot,
)
from fpm_drake.world.contact import (
    FRICTION,
    HUNT_CROSSLEY_DISSIPATION,
    HYDROELASTIC_MODULUS,
    MESH_RESOLUTION_HINT,
    MOVING_COLOUR,
    OBSTACLE_COLOUR,
    POINT_STIFFNESS,
    contact_properties,
)
from fpm_drake.world.drive import (
    KinematicOmniBase,
    OmniBaseDrive,
    PositionsAssembler,
    WheelFault,
    add_wheel_motors,
)
from fpm_drake.world.movers import (
    MovingObstacles,
)

__all__ = [
    'FLOOR_COLOUR', 'FRICTION', 'HUNT_CROSSLEY_DISSIPATION', 'HYDROELASTIC_MODULUS',
    'KinematicOmniBase', 'MESH_RESOLUTION_HINT', 'MOVING_COLOUR', 'MovingObstacles',
    'OBSTACLE_COLOUR', 'OmniBaseDrive', 'POINT_STIFFNESS', 'PositionsAssembler', 'RobotHardware',
    'RobotSetup', 'WheelFault', 'World', 'WorldRobot', 'add_plant_drive', 'add_robot_hardware',
    'add_robot_sensors', 'add_wheel_motors', 'add_world', 'check_free_space', 'connect_bases',
    'contact_properties', 'make_world', 'robot_setups', 'world_robot',
]
