"""The shape of the package: the paper's math stands alone, the schema has one
source, every Drake system documents its ports."""

import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

import fpm_drake.fpm

ROOT = Path(__file__).resolve().parent.parent
COMPILED_MODULES = {"_core", "_compiled"}
"""The compiled core and its adapters: there only where ``pip install -e .``
built the core (fpm_drake.fpm.backend)."""
FPM_MODULES = sorted(f"fpm_drake.fpm.{m.name}"
                     for m in pkgutil.iter_modules(fpm_drake.fpm.__path__)
                     if m.name not in COMPILED_MODULES)


def test_the_math_imports_without_drake_and_nothing_outside_itself():
    # pydrake is made unimportable; each module must import and pull in no
    # fpm_drake module outside fpm_drake.fpm.
    code = (
        "import sys\n"
        "sys.modules['pydrake'] = None\n"
        f"for name in {FPM_MODULES!r}:\n"
        "    __import__(name)\n"
        "outside = sorted(m for m in sys.modules if m.startswith('fpm_drake.')\n"
        "                 and not m.startswith('fpm_drake.fpm'))\n"
        "assert not outside, outside\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert len(FPM_MODULES) >= 10


def test_the_compiled_core_imports_without_drake():
    pytest.importorskip("fpm_drake.fpm._core", reason="the compiled core is not built")
    code = ("import sys\n"
            "sys.modules['pydrake'] = None\n"
            "import fpm_drake.fpm._compiled\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_the_schema_reference_is_generated_from_the_dataclasses():
    from fpm_drake.schema import REFERENCE, render_reference

    assert REFERENCE.read_text() == render_reference(), (
        "docs/scenario_schema.md is stale: run python -m fpm_drake.schema --write")


def test_every_scenario_field_has_a_comment():
    import dataclasses

    from fpm_drake.batch import Suite
    from fpm_drake.scenario import Scenario
    from fpm_drake.schema import _inner, field_comments

    seen, todo, missing = set(), [Scenario, Suite], []
    while todo:
        schema = todo.pop()
        if schema in seen or not dataclasses.is_dataclass(schema):
            continue
        seen.add(schema)
        comments = field_comments(schema)
        for f in dataclasses.fields(schema):
            if not comments.get(f.name):
                missing.append(f"{schema.__name__}.{f.name}")
            inner = _inner(schema.__dataclass_fields__[f.name].type)
            if inner is not None:
                todo.append(inner)
    assert not missing


@pytest.mark.parametrize("module", ["fpm_drake/scenario/spec.py", "fpm_drake/batch/suite.py",
                                    "fpm_drake/fpm/parameters.py", "fpm_drake/fpm/capsule.py"])
def test_yaml_loaded_modules_keep_runtime_annotations(module):
    # yaml_load_typed reads the field types at run time.
    text = (ROOT / module).read_text()
    assert not re.search(r"^from __future__ import annotations", text, re.M)
    assert "field types at run time" in text  # and the file says why


def test_every_leaf_system_documents_its_ports():
    from pydrake.systems.framework import LeafSystem

    from fpm_drake.scenario import load_named_scenario
    from fpm_drake.simulation import make_closed_loop

    scenario = load_named_scenario("paper_gap_method_2")
    checked = 0
    for mode in ("plant", "kinematic"):
        loop = make_closed_loop(scenario.replaced(mode=mode))
        systems = list(loop.diagram.GetSystems())
        for system in systems:
            if not isinstance(system, LeafSystem) or not type(system).__module__.startswith(
                    "fpm_drake"):
                continue
            doc = type(system).__doc__ or ""
            assert ".. pydrake_system::" in doc, type(system).__name__
            block = doc.split(".. pydrake_system::", 1)[1]
            assert re.search(rf"name: {type(system).__name__}\b", block)
            for port in ([system.get_input_port(i) for i in range(system.num_input_ports())]
                         + [system.get_output_port(i)
                            for i in range(system.num_output_ports())]):
                assert f"- {port.get_name()}" in block, (type(system).__name__,
                                                         port.get_name())
            checked += 1
    assert checked >= 10


def _module_imports():
    """Module name → the fpm_drake modules its top level imports (ast, no import)."""
    import ast

    graph = {}
    for path in sorted((ROOT / "fpm_drake").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        targets = set()
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.ImportFrom) and node.module and \
                    node.module.startswith("fpm_drake"):
                targets.add(node.module)
            elif isinstance(node, ast.Import):
                targets.update(a.name for a in node.names if a.name.startswith("fpm_drake"))
        graph[name] = targets
    return graph


@pytest.mark.fast
def test_the_package_has_no_import_cycle():
    graph = _module_imports()
    state, cycle = {}, []

    def visit(module, stack):
        state[module] = "open"
        for target in sorted(graph.get(module, ())):
            if state.get(target) == "open":
                cycle.append(stack + [module, target])
            elif target in graph and target not in state:
                visit(target, stack + [module])
        state[module] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module, [])
    # A package's __init__ importing its own submodules is no cycle.
    real = [c for c in cycle if not c[-1].startswith(c[-2] + ".")
            and not c[-2].startswith(c[-1] + ".")]
    assert not real, real[:3]


@pytest.mark.fast
def test_imports_are_at_the_top_but_for_optional_ones():
    import ast

    optional = {"dask.distributed", "fpm_drake.fpm._core", "fpm_drake.fpm._compiled",
                "matplotlib", "matplotlib.pyplot", "matplotlib.patches",
                "matplotlib.collections", "concurrent.futures", "fpm_drake.cli"}
    local = []
    for path in sorted((ROOT / "fpm_drake").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for inner in ast.walk(node):
                    if isinstance(inner, ast.ImportFrom):
                        names = [f"{inner.module}.{a.name}" if f"{inner.module}.{a.name}"
                                 in optional else inner.module or "" for a in inner.names]
                    elif isinstance(inner, ast.Import):
                        names = [a.name for a in inner.names]
                    else:
                        continue
                    local += [f"{path.name}: {n}" for n in names if n not in optional]
    assert not local, local
