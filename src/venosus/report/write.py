"""The outputs of a fetal run: ``summary.json``, ``histories.csv``, the figures and ``report.html``.

:func:`write_outputs` writes everything from a :class:`~venosus.fetal.run.FetalResult` (nothing is
rerun): the figures are :mod:`venosus.report.plots`, the page :mod:`venosus.report.html`, what
both say about the run :mod:`venosus.report.data`. docs/fetal_report.md describes the files.
"""

from __future__ import annotations

import csv
import dataclasses
import datetime as _dt
import platform
from pathlib import Path

import numpy as np

from venosus import __version__
from venosus.fetal.case import FetalCase
from venosus.fetal.outputs import ML_MIN, site_history, thesis_reference
from venosus.report.plots import FIGURES
from venosus.report.data import (SITES, changed_parameters, ivc_end_drop, reference_source,
                                       thesis_input_differences)
from venosus.report.html import render_html
from venosus.io.outputs import written
from venosus.io.results import write_json
from venosus.units import MMHG


def case_dict(case: FetalCase) -> dict:
    return dataclasses.asdict(case)


def summary_dict(fres, files: list[str] | None = None) -> dict:
    """Flat clinical outputs and S/D/A features (Table 8.4 column names) plus case, calibration, run."""
    out: dict = {}
    out.update(fres.outputs)
    out.update(fres.features)
    rs = fres.result.summary
    out["case"] = case_dict(fres.case)
    out["changed_from_reference"] = {k: v for k, (v, _) in changed_parameters(fres.case).items()}
    out["calibration"] = list(fres.calibration)
    out["run"] = {"venosus_version": __version__, "created": _dt.datetime.now().isoformat(timespec="seconds"),
                  "wall_time_s": fres.wall_time_s, "python": platform.python_version(),
                  "solver": {k: rs[k] for k in ("t_end", "steps", "dt_min", "dt_max", "nodes", "cycles",
                                                "converged", "mass_error_relative", "cycle_change_Pa",
                                                "wall_time_s") if k in rs}}
    out["reference"] = {"source": reference_source(fres.case), "thesis_case": fres.case.thesis_case,
                        "values": thesis_reference(fres.case),
                        "input_differences": {k: list(v) for k, v in thesis_input_differences(fres.case).items()}}
    out["ivc_end"] = ivc_end_drop(fres)
    if files is not None:
        out["files"] = files
    return out


def history_columns(fres) -> dict[str, np.ndarray]:
    """t and the site histories of the whole run in clinical units; headers name the units."""
    case, res = fres.case, fres.result
    cols = {"t_s": np.asarray(res.t)}
    for s in SITES:
        h = site_history(res, case, s)
        cols[f"Q_{s}_ml_min"] = h["Q"] * ML_MIN
        cols[f"Vmean_{s}_cm_s"] = h["Vmean"] * 100
        cols[f"Vmax_{s}_cm_s"] = h["Vmax"] * 100
        cols[f"D_{s}_mm"] = h["D"] * 1e3
        cols[f"p_{s}_mmHg"] = h["p"] / MMHG
    cols["p_UV_mmHg"] = np.asarray(res.probes["IUV_in"]["p"]) / MMHG
    cols["p_IVC_P0W_mmHg"] = np.asarray(case.ivc_forcing()(np.asarray(res.t))) / MMHG
    return cols


def write_histories(fres, path) -> Path:
    path = Path(path)
    cols = history_columns(fres)
    names = list(cols)
    data = np.column_stack([cols[n] for n in names])
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in data:
            w.writerow([f"{v:.7g}" for v in row])
    return path


#: every file :func:`write_outputs` writes into its folder
OUTPUT_FILES = ("summary.json", "histories.csv", *FIGURES, "report.html")


def write_outputs(fres, out_dir, scenario: str | None = None) -> dict[str, Path]:
    """Write summary.json, histories.csv, the PNG figures and report.html; return name -> path.

    The data files come first, so that a failure to write a figure or the page still leaves them; an
    ``OSError`` becomes a one-line :class:`~venosus.errors.OutputError` naming what was written.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    files = list(OUTPUT_FILES)
    done: list[str] = []
    with written(out_dir / "histories.csv", done):
        paths["histories"] = write_histories(fres, out_dir / "histories.csv")
    done.append("histories.csv")
    with written(out_dir / "summary.json", done):
        paths["summary"] = write_json(out_dir / "summary.json", summary_dict(fres, files))
    done.append("summary.json")
    figures = {}
    for name, fn in FIGURES.items():
        with written(out_dir / name, done):
            figures[name] = fn(fres, out_dir / name)
        paths[Path(name).stem] = figures[name]
        done.append(name)
    report = out_dir / "report.html"
    with written(report, done):
        report.write_text(render_html(fres, figures, files, scenario), encoding="utf-8")
    paths["report"] = report
    return paths
