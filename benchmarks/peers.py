"""What the peer benchmarks (``peer_womersley.py``, ``peer_fsi_tube.py``) share: the ambit-fe check,
package versions, the venosus commit a row ran on, one row per process, the machine's description
and the ``--append`` merge of a results file.

A benchmark script runs each row as ``python SCRIPT --row JSON`` in its own process (clean PETSc
options, memory and timings); that process prints one line ``ROW {json}`` with the row's results.
"""

from __future__ import annotations

import importlib.util
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

ROOT = pathlib.Path(__file__).resolve().parents[1]


def have_ambit() -> bool:
    return importlib.util.find_spec("ambit_fe") is not None


def dist_version(name: str) -> str | None:
    from importlib import metadata

    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def venosus_tree() -> str | None:
    """The commit of the venosus checkout, with the files of src/venosus edited but not committed."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, timeout=30).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "src/venosus"], cwd=ROOT, capture_output=True,
                               text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    edited = sorted(line[3:] for line in dirty.splitlines())
    return (head + (f" + uncommitted edits of {', '.join(edited)}" if edited else "")) or None


def run_row(script: str, spec: dict, timeout: float, *, progress: str | None = None, tail: int = 15,
            skip: Callable[[str], bool] = lambda line: False) -> dict:
    """``spec`` run by ``script --row`` in its own process; its ``ROW`` results, or ``spec`` with an
    ``error`` (and the last ``tail`` lines of its output not matched by ``skip``). With ``progress`` (a
    name) the process' stderr goes to a log file whose path is printed, to follow a long run."""
    cmd = [sys.executable, str(pathlib.Path(script).resolve()), "--row", json.dumps(spec)]
    load = os.getloadavg()[0]
    spec = {**spec, "venosus_tree": venosus_tree()}
    w0 = time.perf_counter()
    with tempfile.NamedTemporaryFile("w+", prefix=f"{pathlib.Path(script).stem}_{spec['code']}_", suffix=".log",
                                     delete=False) as err:
        if progress is not None:
            print(f"  ({progress}: progress in {err.name})", file=sys.stderr, flush=True)
        try:
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=err, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {**spec, "error": f"timed out after {timeout:.0f} s"}
        err.seek(0)
        stderr = err.read()
    for line in p.stdout.splitlines():
        if line.startswith("ROW "):
            os.unlink(err.name)
            row = {**json.loads(line[4:]), "venosus_tree": spec["venosus_tree"],
                   "load_average_1min": [load, os.getloadavg()[0]]}
            return row | ({"row_wall_s": time.perf_counter() - w0} if progress is not None else {})
    if progress is None:
        os.unlink(err.name)
    msg = [m for m in (stderr or p.stdout).strip().splitlines() if not skip(m)]
    return {**spec, "error": msg[-1] if msg else f"exit {p.returncode}, no output", "stderr_tail": msg[-tail:]}


def run_plan(plan: list[dict], timeout: float, run: Callable[[dict, float], dict],
             fmt: Callable[[dict], str]) -> list[dict]:
    """Every row of ``plan`` by ``run``, each printed by ``fmt`` as it finishes."""
    rows = []
    for spec in plan:
        rows.append(run(spec, timeout))
        print(fmt(rows[-1]), flush=True)
    return rows


def appended(out: pathlib.Path, rows: list[dict], same: Callable[[dict], bool],
             key: Callable[[dict], object]) -> tuple[list[dict], list[str], list[dict] | None]:
    """``--append``: ``(rows, commands, kept)`` with the rows of ``out`` that this run did not redo
    put first, when ``same(meta)`` says ``out`` holds the same case (``kept`` None otherwise: the file
    is overwritten), and the commands that made them."""
    old = json.loads(out.read_text())
    if not same(old["meta"]):
        return rows, [], None
    done = {key(r) for r in rows}
    kept = [r for r in old["rows"] if key(r) not in done]
    return kept + rows, old["meta"].get("commands", [old["meta"].get("command")]), kept


def machine(ambit: bool) -> dict:
    """The meta fields of every peer results file: ambit-fe's presence and version, DOLFINx, machine."""
    return {"ambit_installed": ambit, "ambit_version": dist_version("ambit-fe"),
            "dolfinx": dist_version("dolfinx-solver-real") or dist_version("fenics-dolfinx"),
            "machine": f"{platform.machine()}, {os.cpu_count()} cores", "ranks": 1,
            "threads": os.environ.get("OMP_NUM_THREADS")}
