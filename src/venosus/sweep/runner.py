"""``venosus fetal sweep``: run the samples of a sweep file on Dask, write results as they arrive, resume.

* Execution: ``dask.distributed``, a :class:`~distributed.LocalCluster` of ``--workers`` single-threaded
  worker processes by default, or an existing scheduler (``--scheduler tcp://host:8786``) to scale out.
  Each sample is one task (:func:`run_sample`); its workers need venosus installed.
* Files in ``--out DIR``, written as each result arrives: :mod:`venosus.sweep.results`.
* Failures: a sample whose run raises a :class:`~venosus.errors.VenosusError` (no periodic state,
  calibration not converged, unstable integration) is recorded with ``status: failed`` and its
  message; the sweep goes on. Any other exception is a bug: the sweep stops with it (what finished is
  kept).
* Resume: the samples already in ``results.jsonl`` are not run again. Each line carries the hash of
  every input of its case (:func:`venosus.sweep.sampling.case_key`); if a recorded sample's inputs differ
  from what the sweep file now gives for that index, the sweep is refused (use a new ``--out``).
  Changes that keep the recorded samples (more Monte Carlo samples, other summary outputs, a new
  name) resume. ``--retry-failed`` runs the failed samples again.
"""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from venosus.io.outputs import output_dir
from venosus.runtime import one_blas_thread
from venosus.errors import InputError, VenosusError
from venosus.sweep.sampling import Sample, expand
from venosus.sweep.results import (PLOT, RESULTS, SUMMARY_CSV, TABLE, append_record, read_results,
                                         write_manifest, write_plot, write_summary, write_table)
from venosus.sweep.spec import SweepSpec, builtin_sweep_path, builtin_sweeps, load_sweep


def default_workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


# -- one task ----------------------------------------------------------------------------------------
def _clean(value):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


def run_sample(index: int, parameters: dict, case, key: str) -> dict:
    """Run one sample (a Dask task): the record written to ``results.jsonl``.

    A :class:`VenosusError` of the model (ConvergenceError, StabilityError, ...) becomes a failed
    record carrying its message; any other exception propagates.
    """
    import socket

    from venosus.fetal.run import run_case

    t0 = time.perf_counter()
    rec = {"index": index, "key": key, "status": "ok", "parameters": parameters, "outputs": {},
           "features": {}, "error": None, "wall_time_s": None,
           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    try:
        with one_blas_thread():  # a Dask worker process: the same thread rule as the CLI
            res = run_case(case)
    except VenosusError as exc:
        rec["status"] = "failed"
        rec["error"] = f"{type(exc).__name__}: {exc}"
    else:
        rec["outputs"] = {k: _clean(v) for k, v in res.outputs.items()}
        rec["features"] = {k: _clean(v) for k, v in res.features.items()}
    rec["wall_time_s"] = round(time.perf_counter() - t0, 3)
    return rec


# -- resume ------------------------------------------------------------------------------------------
def check_resume(records: dict[int, dict], samples: list[Sample], spec: SweepSpec, path: Path) -> None:
    """Refuse to resume when a recorded sample is not the sample the sweep file now defines."""
    for idx in sorted(records):
        rec = records[idx]
        if idx < 0 or idx >= len(samples):
            raise InputError(f"{path}: sample {idx} was run, but {spec.source} now defines samples 0.."
                             f"{len(samples) - 1}: the sweep file changed incompatibly since; use a new "
                             f"--out directory (or delete {path})")
        s = samples[idx]
        if rec["key"] != s.key:
            old = rec.get("parameters") or {}
            diff = [f"{k}: {old.get(k)!r} then, {v!r} now" for k, v in s.parameters.items() if old.get(k) != v]
            diff += [f"{k}: {v!r} then, not set now" for k, v in old.items() if k not in s.parameters]
            what = "; ".join(diff[:3]) + (" ..." if len(diff) > 3 else "") if diff else \
                "the base case or the fixed parameters differ"
            raise InputError(f"{path}: sample {idx} was run with other inputs than {spec.source} now "
                             f"gives ({what}): the sweep file changed incompatibly since; use a new --out "
                             f"directory (or delete {path}) to run it")


# -- the sweep ---------------------------------------------------------------------------------------
@dataclass
class SweepRun:
    spec: SweepSpec
    out: Path
    records: dict = field(default_factory=dict)
    reused: int = 0          # samples found in results.jsonl
    ran: int = 0             # samples run by this call
    wall_time_s: float = 0.0
    summary: dict | None = None

    @property
    def ok(self) -> int:
        return sum(r["status"] == "ok" for r in self.records.values())

    @property
    def failed(self) -> int:
        return sum(r["status"] == "failed" for r in self.records.values())


#: the Dask comm protocols a --scheduler address may name (ucx and the like need extra packages)
SCHEDULER_PROTOCOLS = ("tcp", "tls")


def check_scheduler(address: str) -> str:
    """``--scheduler``: ``tcp://host:port``, ``tls://host:port`` or ``host:port`` (before connecting)."""
    proto, sep, rest = address.partition("://")
    if not sep:
        proto, rest = "tcp", address
    host, colon, port = rest.rpartition(":")
    if proto not in SCHEDULER_PROTOCOLS or not colon or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"--scheduler {address!r}: expected a Dask scheduler address "
                         f"{' or '.join(p + '://HOST:PORT' for p in SCHEDULER_PROTOCOLS)} (e.g. tcp://10.0.0.5:8786)")
    return address


def _connect(scheduler: str | None, workers: int):
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        check_scheduler(scheduler)
        try:
            return Client(scheduler, timeout="20s"), None
        except (OSError, TimeoutError, ValueError, ImportError, RuntimeError) as exc:
            raise InputError(f"--scheduler {scheduler}: cannot connect to a Dask scheduler there "
                             f"({type(exc).__name__}: {exc})") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0")
    return Client(cluster), cluster


def run_sweep(sweep: str | Path, out: str | Path, *, scheduler: str | None = None,
              workers: int | None = None, progress: bool = False, retry_failed: bool = False,
              limit: int | None = None, client=None, on_record=None) -> SweepRun:
    """Run (or resume) a sweep; see the module docstring.

    ``client``: an existing ``dask.distributed.Client`` to use (not closed here); otherwise one is made
    for ``scheduler`` or a local cluster of ``workers`` processes. ``limit``: run at most this many new
    samples. ``on_record(record)`` is called after each record is written.
    """
    t0 = time.perf_counter()
    spec = load_sweep(sweep)
    samples = expand(spec)
    out = output_dir(out, files=(RESULTS, TABLE, SUMMARY_CSV, PLOT))
    results = out / RESULTS
    records = read_results(results)
    check_resume(records, samples, spec, results)
    run = SweepRun(spec, out, records)
    todo = [s for s in samples if s.index not in records
            or (retry_failed and records[s.index]["status"] == "failed")]
    run.reused = len(samples) - len(todo)
    if limit is not None:
        todo = todo[:limit]
    write_manifest(out, spec, len(samples))
    if todo:
        _execute(run, todo, len(samples), scheduler, workers, progress, client, on_record)
    write_table(out / TABLE, spec, records)
    run.summary = write_summary(out, spec, records, len(samples))
    write_plot(out / PLOT, spec, records)
    run.wall_time_s = time.perf_counter() - t0
    return run


def _execute(run: SweepRun, todo: list[Sample], total: int, scheduler, workers, progress, client,
             on_record) -> None:
    from dask.distributed import as_completed

    own = client is None
    cluster = None
    if own:
        n = workers if workers is not None else default_workers()
        client, cluster = _connect(scheduler, max(1, min(n, len(todo))))
    bar = None
    futures = []
    try:
        futures = [client.submit(run_sample, s.index, s.parameters, s.case, s.key, pure=False) for s in todo]
        if progress:
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                       TimeElapsedColumn, TimeRemainingColumn)

            bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                           TimeElapsedColumn(), TimeRemainingColumn(), transient=False)
            bar.start()
            task = bar.add_task(run.spec.name[:40], total=total, completed=total - len(todo))
        results = run.out / RESULTS
        for fut in as_completed(futures):
            rec = fut.result()
            append_record(results, rec)
            run.records[rec["index"]] = rec
            run.ran += 1
            write_table(run.out / TABLE, run.spec, run.records)
            if bar is not None:
                bar.update(task, advance=1)
            if on_record is not None:
                on_record(rec)
    finally:
        if bar is not None:
            bar.stop()
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
        else:
            for f in futures:
                if not f.done():
                    f.cancel()


# -- command line ------------------------------------------------------------------------------------
def register_sweep(fetal_subparsers) -> None:
    """Add ``sweep`` to the subparsers of ``venosus fetal``."""
    p = fetal_subparsers.add_parser(
        "sweep", help="run a parameter grid or a Monte Carlo sample of a case on Dask (resumable)",
        description="Run the samples of a sweep file (a grid of parameter values or a Monte Carlo sample "
                    "of the uncertain inputs) on a local Dask cluster or an existing scheduler, writing "
                    "each result as it arrives; rerun the same command to resume an interrupted sweep.")
    p.add_argument("sweep", metavar="SWEEP", help=f"sweep file (YAML), or a built-in sweep ({', '.join(builtin_sweeps())})")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder (results.jsonl, results.csv, "
                                                           "summary.csv/json, sweep.png)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="address of a running Dask scheduler (e.g. tcp://host:8786); default: a local cluster")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help=f"worker processes of the local cluster (default min(2, CPUs) = {default_workers()})")
    p.add_argument("--retry-failed", action="store_true", help="run again the samples recorded as failed")
    p.add_argument("--limit", type=int, default=None, metavar="N",
                   help="run at most N new samples this time (the rest on a later call)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=sweep_command)


def _sweep_path(ref: str) -> Path:
    p = Path(ref)
    if p.exists() or p.suffix in (".yaml", ".yml"):
        return p
    return builtin_sweep_path(ref)


def sweep_command(args) -> int:
    """Handler of ``venosus fetal sweep``."""
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers {args.workers}: expected an integer >= 1")
    if args.workers is not None and args.scheduler:
        raise InputError("--workers sets the size of the local cluster; with --scheduler the scheduler's "
                         "workers run the samples (give one of the two)")
    if args.limit is not None and args.limit < 1:
        raise InputError(f"--limit {args.limit}: expected an integer >= 1")
    if args.scheduler is not None:
        check_scheduler(args.scheduler)
    path = _sweep_path(args.sweep)
    run = run_sweep(path, args.out, scheduler=args.scheduler, workers=args.workers,
                    progress=not args.no_progress and sys.stderr.isatty(),
                    retry_failed=args.retry_failed, limit=args.limit)
    n = run.spec.size
    missing = n - len(run.records)
    text = (f"sweep '{run.spec.name}': {n} samples ({run.ran} run now, {run.reused} from an earlier run; "
            f"{run.ok} ok, {run.failed} failed"
            + (f", {missing} not yet run" if missing else "") + f") in {run.wall_time_s:.1f} s; "
            f"{args.out}/{SUMMARY_CSV}, {RESULTS}, {TABLE}, {PLOT}")
    print(text)
    if run.failed:
        first = next(r for r in run.records.values() if r["status"] == "failed")
        print(f"  first failure: sample {first['index']}: {first['error']}")
    return 0
