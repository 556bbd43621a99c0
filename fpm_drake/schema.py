"""The scenario and suite schema reference, generated from the dataclasses.

The comment above each field of :class:`fpm_drake.scenario.Scenario` (and of
everything it contains) and of :class:`fpm_drake.batch.Suite` is the one
source of the schema's documentation; this module turns those comments, the
field types and the defaults into ``docs/scenario_schema.md``:

    python -m fpm_drake.schema --write     # regenerate docs/scenario_schema.md

``tests/test_structure.py`` checks that the committed file is current.
"""

import argparse
import ast
import dataclasses
import functools
import inspect
import json
import math
import sys
import textwrap
import types
import typing
from pathlib import Path

from fpm_drake.batch import Suite
from fpm_drake.fpm.validation import field_bounds
from fpm_drake.scenario import PLANT_CONFIG_BOUNDS, Scenario

REFERENCE = Path(__file__).resolve().parent.parent / "docs" / "scenario_schema.md"
DRAKE_STRUCT_DOCS = {
    "MultibodyPlantConfig": "https://drake.mit.edu/doxygen_cxx/"
                            "structdrake_1_1multibody_1_1_multibody_plant_config.html",
}


@functools.cache
def field_comments(cls) -> dict:
    """Field name → the comment written above it in ``cls``'s source."""
    source = textwrap.dedent(inspect.getsource(cls))
    lines = source.splitlines()
    comments = {}
    for node in ast.parse(source).body[0].body:
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            above = []
            row = node.lineno - 2
            while row >= 0 and lines[row].strip().startswith("#"):
                above.insert(0, lines[row].strip().lstrip("#").strip())
                row -= 1
            comments[node.target.id] = " ".join(above)
    return comments


def _fields(schema, default=None) -> list:
    """[(name, type, default)] of a dataclass or a Drake struct (``__fields__``);
    the defaults are those of ``default`` (the instance the enclosing field's
    default makes) or of ``schema()``."""
    default = schema() if default is None else default
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return [(f.name, hints[f.name], getattr(default, f.name))
                for f in dataclasses.fields(schema)]
    return [(f.name, f.type, getattr(default, f.name)) for f in schema.__fields__]


def _bounds(schema) -> dict:
    """Field name → Bounds: the dataclass's own, or those the scenario
    declares for a Drake struct."""

    if dataclasses.is_dataclass(schema):
        return field_bounds(schema)
    return PLANT_CONFIG_BOUNDS if schema.__name__ == "MultibodyPlantConfig" else {}


def _nested_default(kind, value):
    """The default instance of a nested struct field (None for lists and
    optional structs: their tables show the struct's own defaults)."""
    return value if _is_struct(kind) else None


def _is_struct(kind) -> bool:
    return dataclasses.is_dataclass(kind) or hasattr(kind, "__fields__")


def _inner(kind):
    """The struct inside ``kind`` (itself, ``list[X]`` or ``X | None``), or None."""
    origin = typing.get_origin(kind)
    if origin is list:
        return _inner(typing.get_args(kind)[0])
    if origin is typing.Union or origin is types.UnionType:
        inner = [a for a in typing.get_args(kind) if a is not type(None)]
        return _inner(inner[0]) if len(inner) == 1 else None
    return kind if _is_struct(kind) else None


def _type_name(kind) -> str:
    origin = typing.get_origin(kind)
    if origin is list:
        return f"list of {_type_name(typing.get_args(kind)[0])}"
    if origin is dict:
        key, value = typing.get_args(kind)
        return f"mapping {_type_name(key)} → {_type_name(value)}"
    if origin is typing.Union or origin is types.UnionType:
        return " or ".join("null" if a is type(None) else _type_name(a)
                           for a in typing.get_args(kind))
    return {float: "number", int: "integer", bool: "true/false", str: "text"}.get(
        kind, getattr(kind, "__name__", str(kind)))


def _default(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[]" if not value else json.dumps(value) if all(
            isinstance(v, (int, float, list)) for v in value) else f"{len(value)} entries"
    return "see below"


def _section(path: str, schema, sections: list, default=None) -> None:
    """Appends the table of ``schema`` at ``path`` (defaults from ``default``,
    the instance its enclosing field makes) and then its sub-structs."""
    comments = field_comments(schema) if dataclasses.is_dataclass(schema) else {}
    required = set(getattr(schema, "REQUIRED_KEYS", ()))
    name = schema.__name__
    title = f"`{path}` ({name})" if path else f"The top level ({name})"
    doc = inspect.getdoc(schema) if dataclasses.is_dataclass(schema) else None
    lines = [f"### {title}", ""]
    if doc:
        lines += [" ".join(doc.split("\n\n")[0].split()), ""]
    if name in DRAKE_STRUCT_DOCS:
        lines += [f"Drake's own struct, loaded as Drake loads it: see [{name}]"
                  f"({DRAKE_STRUCT_DOCS[name]}).", ""]
    lines += ["| key | type | default | allowed | meaning |", "|---|---|---|---|---|"]
    nested = []
    bounds = _bounds(schema)
    for key, kind, value in _fields(schema, default):
        meaning = comments.get(key, "")
        if key in required:
            meaning = ("**required.** " + meaning).strip()
        allowed = bounds[key].text() if key in bounds else ""
        lines.append(f"| `{key}` | {_type_name(kind)} | {_default(value)} | "
                     f"{allowed.replace('|', '/')} | {meaning.replace('|', '/')} |")
        inner = _inner(kind)
        if inner is not None:
            is_list = typing.get_origin(kind) is list
            sub_path = (f"{path}.{key}" if path else key) + ("[i]" if is_list else "")
            nested.append((sub_path, inner, _nested_default(kind, value)))
    sections.append("\n".join(lines) + "\n")
    for sub_path, inner, value in nested:
        _section(sub_path, inner, sections, value)


def render_reference() -> str:
    """The whole reference (Markdown)."""

    sections = [
        "# Scenario and suite schema\n\n"
        "Generated from the dataclasses' field comments by `python -m fpm_drake.schema "
        "--write`; do not edit by hand.\n\n"
        "Units: metres, seconds, radians (counter-clockwise positive; world frame x right, "
        "y up). Unknown keys, keys given twice and values of the wrong kind are errors that "
        "name the full path (e.g. `world.cylinders[0].radiuss`); every value is range-"
        "checked after loading; missing keys take the defaults below. YAML cannot compute: "
        "write π/4 as `0.7853981633974483`.\n",
        "## Scenarios (`diagrams/*.yaml`, `fpm-drake simulate FILE`)\n"]
    _section("", Scenario, sections)
    sections.append("## Suites (`fpm_drake/suites/*.yaml`, `fpm-drake batch FILE`)\n")
    _section("", Suite, sections)
    return "\n".join(sections)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="The scenario and suite schema reference.")
    parser.add_argument("--write", action="store_true",
                        help=f"write it to {REFERENCE.relative_to(REFERENCE.parent.parent)}")
    args = parser.parse_args(argv)
    text = render_reference()
    if args.write:
        REFERENCE.parent.mkdir(parents=True, exist_ok=True)
        REFERENCE.write_text(text)
        print(REFERENCE)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
