"""A suite: entries of a generator family, parameter grids, seeds and methods,
loaded from YAML and expanded into one task per run.

This module does not use ``from __future__ import annotations``: the YAML
loader reads the field types at run time.
"""

import dataclasses
import inspect
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from fpm_drake.fpm.parameters import METHODS
from fpm_drake.fpm.validation import ParameterError, require_choice, shown
from fpm_drake.generators import (
    FAMILIES,
    generate,
    mirrored,
    with_method,
)
from fpm_drake.robot_model import model_outlines
from fpm_drake.scenario import (
    SIMULATION_MODES,
    ScenarioError,
    folder_inside,
    load_scenario,
    load_typed,
    model_relative_to,
    model_stem,
    require_safe_name,
    resolve_builtin,
)

RESERVED_PARAMETERS = {"seed", "method", "mode"}
"""Generator arguments a suite sets itself (seeds, methods, mode)."""


@dataclass
class SuiteEntry:
    """One generator family with its parameters."""

    # A generator family: gap, four_column_gap, corridor, random_clutter,
    # moving_crossing, mixed_world, ... (fpm_drake.generators.FAMILIES).
    family: str = "gap"
    # Fixed numeric parameters of the generator.
    params: dict[str, float] = field(default_factory=dict)
    # Numeric parameters swept: every combination of the lists is run.
    grid: dict[str, list[float]] = field(default_factory=dict)
    # Fixed text parameters (e.g. kind: walls).
    options: dict[str, str] = field(default_factory=dict)
    # The seeds to run (integers >= 0).
    seeds: list[int] = field(default_factory=lambda: [0])
    # Also run every world mirrored (y -> -y, fpm_drake.generators.mirrored;
    # its name gains _mirror): twins that measure the method's symmetry.
    mirror_twins: bool = False
    # The robot model of these worlds (robot.model: a package:// URL or a
    # URDF/SDFormat file, relative to the suite file); empty: the
    # generator's, the shipped wide robot.
    # Each world's name gains the model file's stem.
    robot: str = ""


@dataclass
class Suite:
    """A set of runs: the entries × their grids × seeds × methods."""

    # Identifier and the default output folder out/batch/<name>: 1-100
    # letters, digits and _ . + - (no separators, no '..').
    name: str = "suite"
    # Free text.
    description: str = ""
    # kinematic (fast, the default for sweeps) | plant.
    mode: str = "kinematic"
    # Which of capsule (Method II) and circle (Method I) to run.
    methods: list[str] = field(default_factory=lambda: ["capsule", "circle"])
    # The generator families.
    entries: list[SuiteEntry] = field(default_factory=list)


@dataclass
class RunTask:
    """One run to do (picklable: sent to pool and Dask workers; the scenario
    travels as the YAML text Drake writes, since Drake's structs in it, such as
    MultibodyPlantConfig, do not pickle)."""

    run_id: str
    family: str
    method: str
    seed: int
    parameters: dict
    scenario_yaml: str
    run_dir: str
    mirrored: bool = False

    def scenario(self):
        """The run's scenario, loaded from its YAML text."""
        return load_scenario(data=self.scenario_yaml)


def suite_path(name_or_path: str) -> Path:
    """A suite file: an existing path, or a built-in suite's name."""
    return resolve_builtin(str(name_or_path), "fpm_drake.suites", "suite")


def load_suite(name_or_path: str) -> Suite:
    """A suite from a YAML file or a built-in name (``fpm_drake/suites``)."""
    path = suite_path(name_or_path)
    suite = load_typed(Suite, path, kind="suite")
    for entry in suite.entries:  # a model file relative to the suite file
        if entry.robot:
            entry.robot = model_relative_to(entry.robot, Path(path).parent)
    try:
        check_suite(suite)
    except ParameterError as error:
        raise ScenarioError(f"{path}: {error}") from None
    return suite


MAX_RUNS = 10_000
"""The most runs a suite may expand to (about a day on a 2-core machine)."""


def check_suite(suite: Suite) -> None:
    """Raises ScenarioError unless the suite can be expanded: a safe name, a
    mode, methods, entries of known families with seeds, no reserved
    parameter, every required generator parameter given, at most MAX_RUNS
    runs."""
    require_safe_name("name", suite.name)
    require_choice("mode", suite.mode, SIMULATION_MODES)
    if not suite.methods:
        raise ScenarioError("methods must list at least one of capsule, circle")
    for method in suite.methods:
        require_choice("methods[]", method, METHODS)
    if not suite.entries:
        raise ScenarioError("entries is empty: a suite needs at least one generator family")
    for i, entry in enumerate(suite.entries):
        require_choice(f"entries[{i}].family", entry.family, tuple(FAMILIES))
        if not entry.seeds or any(isinstance(v, bool) or v < 0 for v in entry.seeds):
            raise ScenarioError(f"entries[{i}].seeds must list integers >= 0 (got "
                                f"{entry.seeds!r})")
        given = set(entry.params) | set(entry.grid) | set(entry.options)
        signature = inspect.signature(FAMILIES[entry.family]).parameters
        missing = sorted(name for name, parameter in signature.items()
                         if parameter.default is inspect.Parameter.empty
                         and name not in given | RESERVED_PARAMETERS)
        if missing:
            raise ScenarioError(f"entries[{i}] ({entry.family}) needs {', '.join(missing)} in "
                                f"params or grid")
        unknown = sorted(given - set(signature))
        if unknown:
            raise ScenarioError(f"entries[{i}] ({entry.family}): unknown parameter(s) "
                                f"{', '.join(unknown)}; allowed: {', '.join(signature)}")
        for key, values in entry.grid.items():
            if not values:
                raise ScenarioError(f"entries[{i}].grid.{key} is empty")
        for key, value in list(entry.params.items()) + [(k, v) for k, values in
                                                        entry.grid.items() for v in values]:
            if not math.isfinite(value):
                raise ScenarioError(f"entries[{i}] ({entry.family}).{key} must be a finite "
                                    f"number (got {shown(value)})")
        if entry.robot:
            try:
                model_outlines("none", entry.robot)
            except ParameterError as error:
                raise ScenarioError(f"entries[{i}].robot: {error}") from None
        for group in ("params", "grid", "options"):
            for key in sorted(RESERVED_PARAMETERS & set(getattr(entry, group))):
                raise ScenarioError(f"entries[{i}].{group}.{key}: the suite sets this "
                                    f"(use the entry's seeds, the suite's methods or mode)")
    runs = suite_size(suite)
    if runs > MAX_RUNS:
        raise ScenarioError(f"the suite expands to {runs} runs (grids × seeds × methods); at "
                            f"most {MAX_RUNS} are accepted: split it into smaller suites")


def suite_size(suite: Suite) -> int:
    """The number of runs of a suite: per entry, the grid's points × seeds
    (twice that with mirror_twins), times the methods."""
    return len(suite.methods) * sum(
        math.prod(len(values) for values in entry.grid.values()) * len(entry.seeds)
        * (2 if entry.mirror_twins else 1) for entry in suite.entries)


def _typed(family: str, parameters: dict) -> dict:
    """YAML numbers as the generator expects them (ints where its default is an int)."""
    defaults = inspect.signature(FAMILIES[family]).parameters
    typed = {}
    for key, value in parameters.items():
        default = defaults[key].default if key in defaults else None
        if isinstance(default, bool):
            if str(value).lower() not in ("true", "false"):
                raise ScenarioError(f"{family}.{key} must be true or false (got {shown(value)})")
            typed[key] = str(value).lower() == "true"
        elif isinstance(default, int):
            if not float(value).is_integer():
                raise ScenarioError(f"{family}.{key} must be an integer (got {shown(value)})")
            typed[key] = int(value)
        else:
            typed[key] = value
    return typed


def expand_suite(suite: Suite, out_dir) -> list[RunTask]:
    """Every run of the suite, in a fixed order. Run folders are absolute paths:
    Dask workers on other machines need a file system shared with this one."""
    check_suite(suite)
    out_dir = Path(out_dir).resolve()
    tasks = []
    for i, entry in enumerate(suite.entries):
        keys = list(entry.grid)
        for values in itertools.product(*(entry.grid[k] for k in keys)):
            for seed in entry.seeds:
                parameters = _typed(entry.family, {**entry.params, **dict(zip(keys, values)),
                                                   **entry.options})
                try:
                    base = generate(entry.family, seed=int(seed), mode=suite.mode,
                                    **parameters)
                except (ParameterError, TypeError) as error:
                    raise ScenarioError(f"entries[{i}] ({entry.family}, seed {seed}, "
                                        f"{parameters}): {error}") from None
                if entry.robot:
                    base = with_robot_model(base, entry.robot)
                    parameters = {**parameters, "robot": entry.robot}
                twins = [(base, False)] + ([(mirrored(base), True)] if entry.mirror_twins
                                           else [])
                for world, is_mirror in twins:
                    for method in suite.methods:
                        run_id = f"{world.name}__{method}"
                        tasks.append(RunTask(run_id, entry.family, method, int(seed), parameters,
                                             yaml_dump_typed(with_method(world, method)),
                                             str(folder_inside(out_dir / "runs", run_id,
                                                               "run id")), is_mirror))
    ids = [t.run_id for t in tasks]
    if len(set(ids)) != len(ids):
        duplicated = sorted({i for i in ids if ids.count(i) > 1})
        raise ScenarioError(f"suite {suite.name}: runs repeat: {', '.join(duplicated[:5])}")
    return tasks


def with_robot_model(scenario, model: str):
    """``scenario`` driving the robot ``model``, its name suffixed by the
    model file's stem (a different robot, another world to the batch)."""
    robot = dataclasses.replace(scenario.robot, model=model)
    return dataclasses.replace(scenario, robot=robot,
                               name=f"{scenario.name}_{model_stem(model)}").validate()


def suite_with(suite: Suite, **changes) -> Suite:
    return dataclasses.replace(suite, **changes)
