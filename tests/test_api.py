"""The Python API of ``import venosus``: every entry point resolves lazily to its defining module, has
a docstring of its own, and ``import venosus`` stays light (no 3D stack, no plotting, no solver)."""

from __future__ import annotations

import importlib
import inspect
import json
import subprocess
import sys

import pytest

import venosus

ENTRY_POINTS = sorted(venosus._ENTRY_POINTS)
#: entry points whose defining module has no docstring for them yet (a dataclass's generated signature or
#: nothing): strict xfail, so the list shrinks as soon as the docstring is written there
DOCSTRING_PENDING: dict[str, str] = {}
#: modules ``import venosus`` must not import: the optional 3D stack, plotting, the compiled 1D solver,
#: the sweep cluster and every venosus subpackage
HEAVY = ("dolfinx", "gmsh", "ufl", "basix", "petsc4py", "mpi4py", "matplotlib", "numba", "scipy", "dask",
         "distributed", "h5py")


def own_docstring(obj) -> str:
    """The docstring written for ``obj`` (empty for a dataclass's generated ``Name(field: type, ...)``)."""
    doc = inspect.getdoc(obj) or ""
    name = getattr(obj, "__name__", "")
    if inspect.isclass(obj) and doc.startswith(f"{name}("):
        return ""
    return doc.strip()


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_entry_point_is_the_object_of_its_module(name):
    module, attr = venosus._ENTRY_POINTS[name]
    obj = getattr(venosus, name)
    assert obj is getattr(importlib.import_module(module), attr)
    assert callable(obj)
    assert name in venosus.__all__ and name in dir(venosus)


@pytest.mark.parametrize("name", [
    pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=f"no docstring yet in {DOCSTRING_PENDING[n]}"))
    if n in DOCSTRING_PENDING else n for n in ENTRY_POINTS])
def test_entry_point_has_a_docstring(name):
    assert own_docstring(getattr(venosus, name)), f"venosus.{name} has no docstring"


@pytest.mark.parametrize("name", venosus._PACKAGES)
def test_packages_are_attributes_with_docstrings(name):
    mod = getattr(venosus, name)
    assert mod is importlib.import_module(f"venosus.{name}")
    assert own_docstring(mod), f"venosus.{name} has no module docstring"


def test_the_package_docstring_lists_the_layers_and_every_entry_point():
    doc = venosus.__doc__
    for pkg in venosus._PACKAGES:
        assert f"venosus.{pkg}`" in doc, pkg  # the layer list
    for name in ENTRY_POINTS:
        assert f"| `{name}` |" in doc, name  # the entry-point table


def test_unknown_names_are_attribute_errors():
    with pytest.raises(AttributeError, match="no attribute 'no_such_thing'"):
        venosus.no_such_thing  # noqa: B018
    assert not hasattr(venosus, "fit_wall_typo")


def test_the_type_checking_imports_match_the_table():
    """The ``if TYPE_CHECKING:`` block (what type checkers and the API reference see) names the same
    objects as the lazy table."""
    import ast

    tree = ast.parse(inspect.getsource(venosus))
    block = next(n for n in tree.body if isinstance(n, ast.If) and getattr(n.test, "id", "") == "TYPE_CHECKING")
    seen = {}
    for node in block.body:
        for alias in node.names:
            seen[alias.asname or alias.name] = (node.module, alias.name)
    for name, (module, attr) in venosus._ENTRY_POINTS.items():
        assert seen.get(name) == (module, attr), name
    assert {n for n, (m, _) in seen.items() if m == "venosus"} == set(venosus._PACKAGES)


def _modules_after(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", f"import sys, json\n{code}\nprint(json.dumps(sorted(sys.modules)))"],
                         capture_output=True, text=True, check=True)
    return set(json.loads(out.stdout.splitlines()[-1]))


def test_import_venosus_is_light():
    mods = _modules_after("import venosus")
    loaded = sorted(m for m in mods if m.split(".")[0] in HEAVY)
    assert not loaded, f"import venosus imported {loaded}"
    assert sorted(m for m in mods if m.startswith("venosus.")) == []


def test_the_3d_names_do_not_need_the_3d_stack():
    """Bifurcation, CFDConfig and the mesh/CFD functions resolve without importing DOLFINx or gmsh."""
    mods = _modules_after("import venosus\nvenosus.Bifurcation.from_case(2)\nvenosus.CFDConfig()\n"
                          "venosus.bifurcation_mesh, venosus.run_cfd")
    assert not sorted(m for m in mods if m.split(".")[0] in ("dolfinx", "gmsh", "ufl", "petsc4py", "matplotlib"))
