"""Scenario files: loading one, and the built-in scenarios shipped in ``diagrams/``."""

import importlib.resources
import re
from pathlib import Path, PurePosixPath

from fpm_drake.fpm.validation import (
    ParameterError,
)
from fpm_drake.scenario.limits import ScenarioError
from fpm_drake.scenario.spec import Scenario
from fpm_drake.scenario.typed_yaml import check_raw_sizes, load_typed


def load_scenario(path=None, *, data: str | None = None) -> Scenario:
    """Loads and validates a scenario from a YAML file (or a YAML string). No
    Drake system is built (the obstacle-free poses are checked when the world
    is: :func:`fpm_drake.world.check_free_space`).

    Raises:
        ScenarioError: unknown or repeated keys, wrong types or values out of
            range, an unreadable file; the message names the file and field.
        FileNotFoundError: no such file.
    """
    scenario = load_typed(Scenario, path, data=data, precheck=check_raw_sizes)
    source = str(path) if path is not None else "<string>"
    if path is not None:
        _resolve_model_files(scenario, Path(path).parent)
    try:
        return scenario.validate()
    except ParameterError as error:  # ScenarioError included
        raise ScenarioError(f"{source}: {error}") from None


def model_relative_to(model: str, folder) -> str:
    """A robot model named in a file of ``folder`` (a scenario's or a
    suite's): a relative file path made relative to that folder; a URL
    (``package://``) or an absolute path as it is."""
    if "://" in model or Path(model).is_absolute():
        return model
    return str((Path(folder) / model).resolve())


def model_stem(model: str) -> str:
    """A robot model's file stem as a name part: ``mecanum_cart`` for
    ``package://fpm_drake/mecanum_cart.urdf`` (letters, digits and _ only)."""
    return re.sub(r"[^A-Za-z0-9_]+", "_", PurePosixPath(model.split("://")[-1]).stem)


def _resolve_model_files(scenario: Scenario, folder: Path) -> None:
    """Makes each robot's ``model`` file, if relative, relative to ``folder``
    (the scenario file's, :func:`model_relative_to`)."""
    for spec in [scenario.robot, *scenario.other_robots]:
        spec.model = model_relative_to(spec.model, folder)


def builtin_names(package: str) -> list[str]:
    """The YAML files shipped in ``package`` (e.g. ``fpm_drake.diagrams``), by name."""
    folder = importlib.resources.files(package)
    return sorted(p.name.removesuffix(".yaml") for p in folder.iterdir()
                  if p.name.endswith(".yaml"))


def resolve_builtin(name_or_path: str, package: str, kind: str) -> Path:
    """An existing file, or — for a bare name (no folder, no ``.yaml``) — the
    built-in file of that name in ``package``. A path that does not exist is an
    error, never silently replaced by a built-in of the same name."""
    candidate = Path(name_or_path)
    if candidate.exists():
        return candidate
    if candidate.parent == Path(".") and candidate.suffix == "":
        resource = importlib.resources.files(package) / f"{candidate.name}.yaml"
        if resource.is_file():
            return Path(str(resource))
    raise ScenarioError(f"{kind} '{name_or_path}' is neither a file nor a built-in {kind}; "
                        f"built-in: {', '.join(builtin_names(package))}")


def builtin_scenarios() -> list[str]:
    """Names of the scenario files shipped in ``diagrams/``."""
    return builtin_names("fpm_drake.diagrams")


def scenario_path(name_or_path: str) -> Path:
    """A scenario file: an existing path, or the name of a built-in scenario
    (the files of ``diagrams/``, installed with the package)."""
    return resolve_builtin(name_or_path, "fpm_drake.diagrams", "scenario")


def load_named_scenario(name_or_path: str) -> Scenario:
    return load_scenario(scenario_path(name_or_path))
