"""Scenarios: what one run simulates, as typed dataclasses loaded once from YAML.

- :mod:`.limits` — the one-line error and the limits every field is checked against;
- :mod:`.spec` — the dataclasses themselves (the schema: docs/scenario_schema.md is
  generated from them);
- :mod:`.typed_yaml` — the strict YAML reader (no repeated keys, no unknown keys, the
  right kinds) and Drake's ``yaml_load_typed``;
- :mod:`.files` — scenario files and the built-in scenarios.
"""

from fpm_drake.scenario.files import (
    builtin_names,
    builtin_scenarios,
    load_named_scenario,
    load_scenario,
    model_relative_to,
    model_stem,
    resolve_builtin,
    scenario_path,
)
from fpm_drake.scenario.limits import (
    ANGLE_LIMIT,
    DURATION_LIMIT,
    MAX_OBSTACLES,
    OBSTACLE_GROUPS,
    SAFE_NAME,
    SIZE_LIMIT,
    SPEED_LIMIT,
    WORLD_LIMIT,
    ScenarioError,
    folder_inside,
    require_coordinate,
    require_safe_name,
    require_world_size,
)
from fpm_drake.scenario.spec import (
    ARM_SIDES,
    CONTACT_APPROXIMATIONS,
    CONTACT_MODELS,
    MAX_LOG_SAMPLES,
    MIN_LOG_PERIOD,
    PLANT_CONFIG_BOUNDS,
    SIMULATION_MODES,
    BoxSpec,
    CylinderSpec,
    DriveSpec,
    GoalSpec,
    MovingCylinderSpec,
    OtherRobotSpec,
    Pose2d,
    RobotSpec,
    Scenario,
    SensorSpec,
    SimulationSpec,
    WallSpec,
    WorldSpec,
    default_plant_config,
)
from fpm_drake.scenario.typed_yaml import (
    StrictLoader,
    check_keys,
    load_typed,
    read_yaml,
    schema_fields,
)

__all__ = [
    'ANGLE_LIMIT', 'ARM_SIDES', 'BoxSpec', 'CONTACT_APPROXIMATIONS', 'CONTACT_MODELS',
    'CylinderSpec', 'DURATION_LIMIT', 'DriveSpec', 'GoalSpec', 'MAX_LOG_SAMPLES',
    'MAX_OBSTACLES', 'MIN_LOG_PERIOD', 'MovingCylinderSpec', 'OBSTACLE_GROUPS',
    'OtherRobotSpec', 'PLANT_CONFIG_BOUNDS', 'Pose2d', 'RobotSpec', 'SAFE_NAME',
    'SIMULATION_MODES', 'SIZE_LIMIT', 'SPEED_LIMIT', 'Scenario', 'ScenarioError', 'SensorSpec',
    'SimulationSpec', 'StrictLoader', 'WORLD_LIMIT', 'WallSpec', 'WorldSpec', 'builtin_names',
    'builtin_scenarios', 'check_keys', 'default_plant_config', 'folder_inside',
    'load_named_scenario', 'load_scenario', 'load_typed', 'model_relative_to', 'model_stem',
    'read_yaml', 'require_coordinate',
    'require_safe_name', 'require_world_size', 'resolve_builtin', 'scenario_path',
    'schema_fields',
]
