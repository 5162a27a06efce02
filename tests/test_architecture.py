"""The package layout follows the data flow: imports point down, never up (DEVELOPERS.md).

Walks every import of ``src/venosus`` (module level and inside functions) and fails on an edge that
the layer table below does not allow. The table is the project's architecture: change it only with
the design.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

from tests.conftest import REPO

SRC = REPO / "src" / "venosus"

BASE = {"errors", "units", "runtime"}
#: package -> the venosus packages it may import (besides itself)
ALLOWED = {
    "errors": set(),
    "units": set(),
    "runtime": set(),
    "io": BASE,
    "thesis": BASE | {"io"},
    "lumped": BASE | {"io", "thesis"},
    "clinical": BASE | {"io"},
    "wall": BASE | {"io", "thesis"},
    "fitting": BASE | {"io", "thesis", "wall"},
    "oned": BASE | {"io", "thesis", "lumped", "wall"},
    "coupling": BASE | {"io", "lumped"},
    "threed": BASE | {"io", "thesis", "lumped", "wall", "clinical", "coupling"},
    "fetal": BASE | {"io", "thesis", "lumped", "wall", "fitting", "oned", "clinical"},
    "sweep": BASE | {"io", "thesis", "lumped", "clinical", "fetal"},
    "report": BASE | {"io", "thesis", "lumped", "clinical", "fetal"},
    "cli": None,  # the command line may import every part
}


@functools.cache
def _edges(root: Path = SRC) -> tuple:
    return tuple(_walk(root))


def _walk(root: Path):
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        top = parts[0]
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                q = name.split(".")
                if q[0] == "venosus" and len(q) > 1 and q[1] != top:
                    yield path.relative_to(root), node.lineno, top, q[1]


def test_every_package_is_in_the_layer_table():
    tops = {p.relative_to(SRC).with_suffix("").parts[0] for p in SRC.rglob("*.py")} - {"__init__"}
    assert tops <= set(ALLOWED), f"add {sorted(tops - set(ALLOWED))} to the layer table"


def test_no_import_runs_up_the_data_flow():
    bad = [f"{path}:{line} ({top} -> {target})" for path, line, top, target in _edges()
           if top in ALLOWED and ALLOWED[top] is not None and target not in ALLOWED[top]]
    assert not bad, "imports against the data flow:\n" + "\n".join(bad)


@pytest.mark.parametrize("rule", [("wall", "oned"), ("wall", "fitting"), ("clinical", "fetal"),
                                  ("clinical", "threed"), ("oned", "threed"), ("oned", "fetal"),
                                  ("threed", "fetal"), ("lumped", "oned")])
def test_the_named_edges_of_the_architecture_issue_are_forbidden(rule):
    src, dst = rule
    assert dst not in ALLOWED[src]
    assert not [e for e in _edges() if e[2] == src and e[3] == dst]


def test_the_walker_sees_imports_inside_functions(tmp_path):
    """A lazy upward import inside a function is found (a module-level-only walker would miss it)."""
    (tmp_path / "wall").mkdir()
    (tmp_path / "wall" / "law.py").write_text("import numpy\n\ndef f():\n    from venosus.fetal.case import FetalCase\n")
    assert list(_walk(tmp_path)) == [(Path("wall/law.py"), 4, "wall", "fetal")]
