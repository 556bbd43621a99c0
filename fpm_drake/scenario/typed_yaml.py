"""A strict YAML reader for typed dataclasses.

PyYAML's safe loader refusing repeated keys and non-scalar keys, a check of
the mapping against the dataclass schema (unknown keys, missing required
ones, wrong kinds, with the full path), then Drake's ``yaml_load_typed``.
"""

import dataclasses
import re
import types
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from fpm_drake.fpm.validation import (
    shown,
)
from fpm_drake.scenario.limits import OBSTACLE_GROUPS, ScenarioError, require_world_size


class StrictLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """PyYAML's safe loader, stricter and closer to YAML 1.2 (what Drake's
    loader reads): a key repeated in one mapping is an error (PyYAML would
    silently keep the last value), and ``1e-3`` is a number (YAML 1.1 needs
    ``1.0e-3``; Drake reads both). On libyaml's parser where PyYAML has it
    (an order of magnitude faster than the pure-Python one)."""


def _no_duplicate_keys(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, (str, int, float, bool)) and key is not None:
            mark = key_node.start_mark
            raise ScenarioError(f"a key must be a word, not a {type(key).__name__} (line "
                                f"{mark.line + 1}, column {mark.column + 1})")
        if key in seen:
            mark = key_node.start_mark
            raise ScenarioError(f"key '{key}' appears twice in one mapping (line "
                                f"{mark.line + 1}, column {mark.column + 1}); give it once")
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _no_duplicate_keys)
StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"), list("-+0123456789"))


def read_yaml(path=None, *, data: str | None = None, kind: str = "scenario"):
    """(text, parsed data) of a YAML file or string, with :class:`StrictLoader`.
    Every way a file can be unreadable — missing, a folder, not text, not
    YAML — is a ScenarioError (or FileNotFoundError) naming it."""
    if (path is None) == (data is None):
        raise TypeError("pass exactly one of path or data")
    source = str(path) if path is not None else "<string>"
    if path is not None:
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"{kind} file {source} does not exist")
        if not path.is_file():
            raise ScenarioError(f"{source}: is not a file (a {kind} is one YAML file)")
        try:
            data = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise ScenarioError(f"{source}: is not a text file (a {kind} is YAML text)") from None
        except OSError as error:
            raise ScenarioError(f"{source}: cannot be read ({error.strerror})") from None
    try:
        raw = yaml.load(data, Loader=StrictLoader)  # noqa: S506 — a SafeLoader subclass
    except ScenarioError as error:
        raise ScenarioError(f"{source}: {error}") from None
    except yaml.YAMLError as error:
        raise ScenarioError(f"{source}: not valid YAML: "
                            f"{' '.join(str(error).split())}") from None
    return data, raw


def schema_fields(schema) -> dict:
    """Field name → type of a dataclass or of a Drake serializable struct
    (``__fields__``, e.g. MultibodyPlantConfig); empty for anything else."""
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints[f.name] for f in dataclasses.fields(schema)}
    return {f.name: f.type for f in getattr(schema, "__fields__", ())}


def check_keys(data, schema, path: str) -> None:
    """Rejects YAML keys the schema does not have, mappings that lack a key the
    schema requires (``REQUIRED_KEYS``: e.g. an obstacle's position), and values
    of the wrong kind (a word for a number, a mapping for a list), naming the
    full path. The schema is the dataclasses themselves: nothing is listed twice."""
    origin = typing.get_origin(schema)
    args = typing.get_args(schema)
    if origin is typing.Union or origin is types.UnionType:  # X | None
        inner = [a for a in args if a is not type(None)]
        if data is not None and len(inner) == 1:
            check_keys(data, inner[0], path)
        return
    if origin is list:
        if not isinstance(data, list):
            raise ScenarioError(f"{path} must be a list (got {shown(data)})")
        for i, item in enumerate(data):
            check_keys(item, args[0], f"{path}[{i}]")
        return
    if origin is dict:
        if not isinstance(data, dict):
            raise ScenarioError(f"{path} must be a mapping (got {shown(data)})")
        for key, item in data.items():
            key_text = key if isinstance(key, str) and key.isprintable() else repr(key)
            check_keys(item, args[1], f"{path}.{key_text}")
        return
    if schema is bool:
        if not isinstance(data, bool):
            raise ScenarioError(f"{path} must be true or false (got {shown(data)})")
        return
    if schema in (int, float):
        kinds = (int,) if schema is int else (int, float)
        if isinstance(data, bool) or not isinstance(data, kinds):
            raise ScenarioError(f"{path} must be {'an integer' if schema is int else 'a number'}"
                                f" (got {shown(data)})")
        return
    if schema is str:
        if not isinstance(data, str):
            raise ScenarioError(f"{path} must be a string (got {shown(data)})")
        return
    fields = schema_fields(schema)
    if fields:
        if not isinstance(data, dict):
            raise ScenarioError(f"{path or 'scenario'} must be a mapping of "
                                f"{', '.join(fields)} (got {shown(data)})")
        for key, value in data.items():
            key_text = key if isinstance(key, str) and key.isprintable() else repr(key)
            where = f"{path}.{key_text}" if path else key_text
            if key not in fields:
                raise ScenarioError(f"unknown key '{where}'; allowed keys here: "
                                    f"{', '.join(fields)}")
            check_keys(value, fields[key], where)
        for key in getattr(schema, "REQUIRED_KEYS", ()):
            if key not in data:
                where = f"{path}.{key}" if path else key
                raise ScenarioError(f"missing key '{where}' (required; "
                                    f"{schema.__name__} needs {', '.join(schema.REQUIRED_KEYS)})")


def check_raw_sizes(raw) -> None:
    """Refuses a world too large to build before Drake's typed loader spends
    its time on it."""
    world = raw.get("world") if isinstance(raw, dict) else None
    if isinstance(world, dict):
        require_world_size("world", {group: len(world[group]) for group in OBSTACLE_GROUPS
                                     if isinstance(world.get(group), list)})


def load_typed(schema, path=None, *, data: str | None = None, kind: str = "scenario",
               precheck=None):
    """A ``schema`` dataclass from a YAML file or string: read strictly
    (:func:`read_yaml`), ``precheck(raw)`` if given, checked key by key
    (:func:`check_keys`), then loaded by Drake's ``yaml_load_typed``. Errors
    are ScenarioErrors naming the file."""
    text, raw = read_yaml(path, data=data, kind=kind)
    source = str(path) if path is not None else "<string>"
    try:
        if precheck is not None:
            precheck(raw)
        check_keys({} if raw is None else raw, schema, "")
    except ScenarioError as error:
        raise ScenarioError(f"{source}: {error}") from None
    try:
        return yaml_load_typed(schema=schema, data=text or "{}")
    except (RuntimeError, ValueError, TypeError, AssertionError) as error:
        raise ScenarioError(f"{source}: {error}") from None
