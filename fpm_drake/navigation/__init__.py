"""FPM navigation as parts of a Drake Diagram.

- :mod:`.robot_controllers` — one robot's navigation software wired to its hardware's ports
  (:func:`add_fpm_controllers`: goal source, path guidance, FPM controller, tracker);
- :mod:`.component` — :func:`add_fpm_navigation`: a robot's hardware (motors, base,
  sensors) and its navigation software for a model instance in a plant you built;
  :func:`connect_fpm_navigations` for several robots in one plant.
"""

from fpm_drake.navigation.component import (
    FpmNavigation,
    FpmNavigationConfig,
    add_fpm_navigation,
    connect_fpm_navigations,
)
from fpm_drake.navigation.robot_controllers import (
    NavigationConfig,
    RobotControllers,
    RobotPorts,
    add_fpm_controllers,
)

__all__ = [
    'FpmNavigation', 'FpmNavigationConfig', 'NavigationConfig', 'RobotControllers',
    'RobotPorts', 'add_fpm_controllers', 'add_fpm_navigation', 'connect_fpm_navigations',
]
