"""The files of a sweep in ``--out DIR``: the records as they arrive, the table, the summary, the plot.

- ``results.jsonl``: one JSON line per finished sample (index, key, status ok/failed, the parameters
  the sample sets, outputs, features, error message, wall time), appended and flushed at once;
- ``results.csv``: the same as a table (rewritten after each result);
- ``sweep.json``: what was run (sweep file, its hash, sample count, parameters);
- at the end ``summary.csv``/``summary.json`` (Monte Carlo: n, mean, std, min, 5/50/95th percentiles,
  max of each summary output over the successful samples; grid: the table per grid point and the
  same statistics over the grid) and ``sweep.png``.

:func:`read_results` reads ``results.jsonl`` back for a resume.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.fetal.outputs import OUTPUT_NAMES
from venosus.sweep.spec import FEATURE_NAMES, SweepSpec

RESULTS = "results.jsonl"
TABLE = "results.csv"
MANIFEST = "sweep.json"
SUMMARY_CSV = "summary.csv"
SUMMARY_JSON = "summary.json"
PLOT = "sweep.png"
PERCENTILES = (5, 50, 95)


# -- results.jsonl -----------------------------------------------------------------------------------
def read_results(path: Path) -> dict[int, dict]:
    """The records of a ``results.jsonl`` by sample index (a later line for an index replaces an
    earlier one). A last line cut short by an interruption is dropped from the file; any other bad
    line is an :class:`InputError`."""
    if not path.exists():
        return {}
    text = path.read_text()
    lines = text.split("\n")
    records: dict[int, dict] = {}
    keep = []
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            if n == len(lines) and not text.endswith("\n"):  # the write of the last line was cut short
                print(f"{path}: line {n} is incomplete (an interrupted write); that sample runs again",
                      file=sys.stderr)
                path.write_text("".join(k + "\n" for k in keep))
                break
            raise InputError(f"{path}: line {n}: not a JSON record ({exc.msg}); the file is damaged: "
                             f"remove that line or use a new --out directory") from None
        if (not isinstance(rec, dict) or not isinstance(rec.get("index"), int) or isinstance(rec.get("index"), bool)
                or not isinstance(rec.get("key"), str) or rec.get("status") not in ("ok", "failed")):
            raise InputError(f"{path}: line {n}: not a sweep record (expected index, key and status "
                             f"ok/failed); use a new --out directory")
        records[rec["index"]] = rec
        keep.append(line)
    return records


def append_record(path: Path, rec: dict) -> None:
    """Append one record to ``results.jsonl``, flushed to disk at once."""
    with open(path, "a") as f:
        f.write(json.dumps(rec, allow_nan=False) + "\n")
        f.flush()
        os.fsync(f.fileno())


# -- tables ------------------------------------------------------------------------------------------
def _columns(spec: SweepSpec, records) -> tuple[list[str], list[str]]:
    outs = [k for k in OUTPUT_NAMES if any(k in r["outputs"] for r in records)]
    outs += sorted({k for r in records for k in r["outputs"]} - set(outs) - {"periodic"})
    feats = [k for k in FEATURE_NAMES if any(k in r["features"] for r in records)]
    return outs, feats


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.10g}"
    return str(v)


def write_atomic(path: Path, text: str) -> None:
    """Replace ``path`` with ``text`` in one step (a reader never sees half a file)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_table(path: Path, spec: SweepSpec, records: dict[int, dict]) -> None:
    """``results.csv``: one row per finished sample, in index order."""
    rows = [records[i] for i in sorted(records)]
    params = list(spec.parameter_names)
    outs, feats = _columns(spec, rows)
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["index", "status", *params, *outs, *feats, "wall_time_s", "error"])
    for r in rows:
        w.writerow([r["index"], r["status"], *(_fmt(r["parameters"].get(p)) for p in params),
                    *(_fmt(r["outputs"].get(k)) for k in outs), *(_fmt(r["features"].get(k)) for k in feats),
                    _fmt(r.get("wall_time_s")), r.get("error") or ""])
    write_atomic(path, buf.getvalue())


def write_manifest(out: Path, spec: SweepSpec, n_samples: int) -> None:
    """``sweep.json``: what was run (sweep file, its hash, sample count, parameters)."""
    write_atomic(out / MANIFEST, json.dumps({
        "name": spec.name, "sweep": str(Path(spec.source).resolve()) if Path(spec.source).exists() else spec.source,
        "kind": spec.kind, "samples": n_samples, "definition_hash": spec.definition_hash,
        "base": spec.base_ref, "parameters": list(spec.parameter_names),
        "fixed": dict(spec.fixed)}, indent=2) + "\n")


# -- summary and plot --------------------------------------------------------------------------------
def _value(rec: dict, name: str):
    v = rec["outputs"].get(name, rec["features"].get(name))
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def statistics(records: list[dict], names) -> dict[str, dict]:
    """n, mean, std (ddof 1), min, p5, p50, p95, max of each output over the successful records."""
    out = {}
    for name in names:
        v = np.array([x for r in records if r["status"] == "ok" and (x := _value(r, name)) is not None])
        st = {"n": int(v.size)}
        if v.size:
            st.update(mean=float(v.mean()), std=float(v.std(ddof=1)) if v.size > 1 else 0.0,
                      min=float(v.min()), **{f"p{p}": float(np.percentile(v, p)) for p in PERCENTILES},
                      max=float(v.max()))
        else:
            st.update({k: None for k in ("mean", "std", "min", *(f"p{p}" for p in PERCENTILES), "max")})
        out[name] = st
    return out


def write_summary(out: Path, spec: SweepSpec, records: dict[int, dict], n_samples: int) -> dict:
    """``summary.csv`` and ``summary.json``; returns the JSON object."""
    rows = [records[i] for i in sorted(records)]
    names = list(spec.summary_outputs)
    stats = statistics(rows, names)
    failed = [{"index": r["index"], "parameters": r["parameters"], "error": r["error"]}
              for r in rows if r["status"] == "failed"]
    summary = {"name": spec.name, "sweep": spec.source, "kind": spec.kind, "samples": n_samples,
               "finished": len(rows), "ok": sum(r["status"] == "ok" for r in rows), "failed": len(failed),
               "complete": len(rows) == n_samples, "definition_hash": spec.definition_hash,
               "statistics": stats, "failed_samples": failed}
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    if spec.kind == "grid":
        params = list(spec.parameter_names)
        summary["points"] = [{"index": r["index"], **r["parameters"], "status": r["status"],
                              **{k: _value(r, k) for k in names}} for r in rows]
        w.writerow(["index", *params, "status", *names])
        for p in summary["points"]:
            w.writerow([p["index"], *(_fmt(p[k]) for k in params), p["status"], *(_fmt(p[k]) for k in names)])
    else:
        cols = ["n", "mean", "std", "min", *(f"p{p}" for p in PERCENTILES), "max"]
        w.writerow(["output", *cols])
        for name in names:
            w.writerow([name, *(_fmt(stats[name][c]) for c in cols)])
    write_atomic(out / SUMMARY_CSV, buf.getvalue())
    write_atomic(out / SUMMARY_JSON, json.dumps(summary, indent=2, allow_nan=False) + "\n")
    return summary


def write_plot(path: Path, spec: SweepSpec, records: dict[int, dict]) -> None:
    """``sweep.png``: outputs against the first swept parameter (grid; one line per value of the
    others), or histograms of the outputs (Monte Carlo)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [records[i] for i in sorted(records) if records[i]["status"] == "ok"]
    names = list(spec.summary_outputs)[:12]
    ncol = min(3, len(names))
    nrow = math.ceil(len(names) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.2 * nrow), squeeze=False)
    numeric_x = spec.kind == "grid" and not isinstance(spec.grid[0][1][0], str)
    for ax, name in zip(axes.flat, names):
        if spec.kind == "grid":
            x0 = spec.grid[0][0]
            groups: dict = {}
            for r in rows:
                rest = tuple((k, v) for k, v in r["parameters"].items() if k != x0)
                groups.setdefault(rest, []).append(r)
            for rest, rs in groups.items():
                pts = [(r["parameters"][x0], _value(r, name)) for r in rs if _value(r, name) is not None]
                if not pts:
                    continue
                xs, ys = zip(*pts)
                label = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in rest)
                ax.plot(xs, ys, "o-" if numeric_x else "o", ms=4, label=label or None)
            if len(groups) > 1 and len(groups) <= 8:
                ax.legend(fontsize=6)
            ax.set_xlabel(x0)
        else:
            v = [x for r in rows if (x := _value(r, name)) is not None]
            if v:
                ax.hist(v, bins=max(5, min(30, int(math.sqrt(len(v))) + 2)), color="tab:blue", alpha=0.8)
                ax.axvline(float(np.mean(v)), color="k", lw=1)
            ax.set_ylabel("samples")
        ax.set_title(name, fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    n_fail = sum(r["status"] == "failed" for r in records.values())
    fig.suptitle(f"{spec.name}: {len(rows)} ok" + (f", {n_fail} failed" if n_fail else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
