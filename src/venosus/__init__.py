"""venosus: biomechanics of fetal veins (Leinan 2012).

Packages, in the order of the data flow (each imports only those above it; ``tests/test_architecture.py``
checks it):

- :mod:`venosus.units`, :mod:`venosus.errors`, :mod:`venosus.io`: unit factors, error types, strict
  YAML/CSV/JSON reading and writing
- :mod:`venosus.thesis`: the thesis' tables, read once into typed records
- :mod:`venosus.lumped`: 0D blocks and the IVC forcing (Eq. 8.22), ends of the 1D and 3D models
- :mod:`venosus.clinical`: h, flow, PIV, DPI and the Doppler features (Eqs. 8.3-8.9), model-free
- :mod:`venosus.wall` / :mod:`venosus.fitting`: hyperelastic vein walls and their fits (chapters 6-7)
- :mod:`venosus.oned`: 1D compliant-vessel networks (chapter 9)
- :mod:`venosus.coupling`: partitioned fluid-structure coupling (Gauss-Seidel, Aitken, IQN-ILS; thesis Sec. 3.2), no DOLFINx
- :mod:`venosus.threed`: geometry, meshes and rigid CFD of the IUV / DV / LPV bifurcation (chapter 8)
- :mod:`venosus.fetal`: the fetal venous-return model and its scenarios
- :mod:`venosus.sweep` / :mod:`venosus.report`: parameter sweeps of the fetal model, and its report
- :mod:`venosus.cli`: the ``venosus`` command, one subcommand per part

The Python API: ``import venosus`` is light (nothing above is imported until it is used) and gives the
main entry points by name, each imported on first use from the module that defines it:

| name | what | defined in |
|---|---|---|
| `load_network` | read a 1D network file (native or openBF YAML) | :func:`venosus.oned.config.load_network` |
| `Simulation` | run a 1D network: `Simulation(net, options).run(t_end=..., cycles=...)` | :class:`venosus.oned.simulation.Simulation` |
| `RunResult` | what a run returns: probe histories `t`, `probes[name]["p" / "q" / "A"]` (SI), `summary` | :class:`venosus.oned.simulation.RunResult` |
| `SolverOptions` | time step, run length, periodic tolerance, output interval | :class:`venosus.oned.network.SolverOptions` |
| `read_results` | open a run's `results.h5` (every vessel's p, q, A along its length at the field times, SI) | :func:`venosus.oned.results_file.read` |
| `FetalCase` | every input of the fetal model (Tables 8.1-8.4, case 2 by default) | :class:`venosus.fetal.case.FetalCase` |
| `load_scenario` | a case from a built-in scenario name or a scenario file | :func:`venosus.fetal.scenarios.load_scenario` |
| `builtin_scenarios` | the names of the built-in scenarios (`venosus fetal list`) | :func:`venosus.fetal.scenarios.builtin_names` |
| `run_case` | calibrate a case and run it to periodic state | :func:`venosus.fetal.run.run_case` |
| `FetalResult` | its clinical `outputs`, DV `features`, `calibration` and the 1D `result` | :class:`venosus.fetal.run.FetalResult` |
| `write_outputs` | a run's summary.json, histories.csv, figures and report.html | :func:`venosus.report.write.write_outputs` |
| `read_inflation_csv` | inflation(-extension) data from a CSV file | :func:`venosus.fitting.data.read_inflation_csv` |
| `InflationData` | the same data from arrays (SI) | :class:`venosus.fitting.data.InflationData` |
| `TubeGeometry` | the unloaded radii of a thick-walled tube | :class:`venosus.wall.tube.TubeGeometry` |
| `inflate` | the tube's inner radius and axial force at given pressures (Eqs. 6.3-6.5, 7.7-7.14) | :func:`venosus.wall.tube.inflate` |
| `fit_isotropic` | fit the isotropic model (Eq. 6.8) to (p, ri) data (chapter 6) | :func:`venosus.fitting.chapter6.fit_direct` |
| `fit_fiber` | fit the fiber-dispersion model to (p, ri, Fz) data (chapter 7) | :func:`venosus.fitting.chapter7.fit_direct` |
| `Bifurcation` | the parametric IUV / DV / LPV bifurcation (Fig. 8.2, Table 8.4 cases) | :class:`venosus.threed.geometry.Bifurcation` |
| `bifurcation_mesh` | its second-order gmsh mesh in DOLFINx (grid levels 1-4, Table 8.5) | :func:`venosus.threed.mesh.bifurcation_mesh` |
| `CFDConfig` | one rigid CFD run: case, grid, cycles, ramp, solver | :class:`venosus.threed.cfd.CFDConfig` |
| `run_cfd` | run it with its lumped ends into a folder (summary.json, history.csv, figures) | :func:`venosus.threed.cfd.run` |
| `run_wall_static` | the static analysis of the bifurcation's wall: Zc(P) tables per interface (Fig. 8.5) | :func:`venosus.threed.wall_static.run` |
| `load_ends_calibration` | a calibration of the lumped ends (default: the packaged reference one, Sec. 8.2.2) | :func:`venosus.threed.calibration.load` |

and every package above as an attribute (``venosus.thesis``, ``venosus.clinical``, ...). The 3D names need
the optional DOLFINx and gmsh stack only when they are called (``pip install -e '.[threed]'``). The user
guide and the reference built from these docstrings: ``make docs`` (``site/index.html``).
"""

from __future__ import annotations

import importlib as _importlib
from typing import TYPE_CHECKING

__version__ = "0.1.0"

#: public name -> (module that defines it, its name there); imported on first use (PEP 562)
_ENTRY_POINTS = {
    # 1D networks (chapter 9)
    "load_network": ("venosus.oned.config", "load_network"),
    "Simulation": ("venosus.oned.simulation", "Simulation"),
    "RunResult": ("venosus.oned.simulation", "RunResult"),
    "SolverOptions": ("venosus.oned.network", "SolverOptions"),
    "read_results": ("venosus.oned.results_file", "read"),
    # the fetal model (chapter 8) and its report
    "FetalCase": ("venosus.fetal.case", "FetalCase"),
    "load_scenario": ("venosus.fetal.scenarios", "load_scenario"),
    "builtin_scenarios": ("venosus.fetal.scenarios", "builtin_names"),
    "run_case": ("venosus.fetal.run", "run_case"),
    "FetalResult": ("venosus.fetal.run", "FetalResult"),
    "write_outputs": ("venosus.report.write", "write_outputs"),
    # wall mechanics and fits (chapters 6-7)
    "read_inflation_csv": ("venosus.fitting.data", "read_inflation_csv"),
    "InflationData": ("venosus.fitting.data", "InflationData"),
    "TubeGeometry": ("venosus.wall.tube", "TubeGeometry"),
    "inflate": ("venosus.wall.tube", "inflate"),
    "fit_isotropic": ("venosus.fitting.chapter6", "fit_direct"),
    "fit_fiber": ("venosus.fitting.chapter7", "fit_direct"),
    # the 3D bifurcation (chapter 8; DOLFINx and gmsh are imported when a function needs them)
    "Bifurcation": ("venosus.threed.geometry", "Bifurcation"),
    "bifurcation_mesh": ("venosus.threed.mesh", "bifurcation_mesh"),
    "CFDConfig": ("venosus.threed.cfd", "CFDConfig"),
    "run_cfd": ("venosus.threed.cfd", "run"),
    "run_wall_static": ("venosus.threed.wall_static", "run"),
    "load_ends_calibration": ("venosus.threed.calibration", "load"),
}

#: the packages (and the two base modules), reachable as ``venosus.<name>`` without importing them first
_PACKAGES = ("units", "errors", "io", "thesis", "lumped", "clinical", "wall", "fitting", "oned", "coupling",
             "threed", "fetal", "sweep", "report", "cli")

__all__ = ["__version__", *_ENTRY_POINTS, *_PACKAGES]

if TYPE_CHECKING:  # for type checkers and the API reference; never executed
    from venosus import (cli, clinical, coupling, errors, fetal, fitting, io, lumped, oned, report, sweep,
                         thesis, threed, units, wall)
    from venosus.fetal.case import FetalCase
    from venosus.fetal.run import FetalResult, run_case
    from venosus.fetal.scenarios import builtin_names as builtin_scenarios
    from venosus.fetal.scenarios import load_scenario
    from venosus.fitting.chapter6 import fit_direct as fit_isotropic
    from venosus.fitting.chapter7 import fit_direct as fit_fiber
    from venosus.fitting.data import InflationData, read_inflation_csv
    from venosus.oned.config import load_network
    from venosus.oned.network import SolverOptions
    from venosus.oned.results_file import read as read_results
    from venosus.oned.simulation import RunResult, Simulation
    from venosus.report.write import write_outputs
    from venosus.threed.cfd import CFDConfig
    from venosus.threed.calibration import load as load_ends_calibration
    from venosus.threed.cfd import run as run_cfd
    from venosus.threed.wall_static import run as run_wall_static
    from venosus.threed.geometry import Bifurcation
    from venosus.threed.mesh import bifurcation_mesh
    from venosus.wall.tube import TubeGeometry, inflate


def __getattr__(name: str):
    """The entry point or package ``name``, imported on first use and then kept in this module."""
    if name in _ENTRY_POINTS:
        module, attr = _ENTRY_POINTS[name]
        value = getattr(_importlib.import_module(module), attr)
    elif name in _PACKAGES:
        value = _importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
