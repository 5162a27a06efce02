"""Restart files of a parallel run: one pickle per rank in a ``checkpoint/`` folder.

A coupled 3D run (``venosus fsi tube``, ``venosus dv fsi``) keeps its state after every few steps as
``<out>/checkpoint/rank{r}of{n}.pkl``: each rank writes its own part of the state (its dofs), the
file first written as ``.tmp`` and then renamed, so a run killed while writing keeps the previous
checkpoint. :func:`read` refuses a folder written on another number of ranks, or with other settings
(the ``settings`` dict stored with the state), with a one-line :class:`~venosus.errors.InputError`.
"""

from __future__ import annotations

import pickle
from pathlib import Path

from venosus.errors import InputError
from venosus.io.outputs import written


def path(out: Path, comm) -> Path:
    """This rank's checkpoint file under the output folder ``out``."""
    return Path(out) / "checkpoint" / f"rank{comm.rank}of{comm.size}.pkl"


def write(out: Path, comm, settings: dict, state: dict) -> Path:
    """Write ``state`` (picklable) with ``settings`` for this rank (collective: every rank calls it)."""
    f = path(out, comm)
    if comm.rank == 0:
        f.parent.mkdir(parents=True, exist_ok=True)
    comm.Barrier()
    tmp = f.with_suffix(".tmp")
    with written(tmp), tmp.open("wb") as fh:
        pickle.dump({"settings": settings, "state": state}, fh)
    tmp.replace(f)
    return f


def read(out: Path, comm, settings: dict, flag: str = "--resume") -> dict:
    """This rank's saved state; InputError naming ``flag`` when there is none for this number of ranks
    or when it was written with other ``settings``."""
    f = path(out, comm)
    if not f.is_file():
        raise InputError(f"{flag}: {f} does not exist (expected the checkpoint of a run with --out {out} on "
                         f"{comm.size} rank(s))")
    with f.open("rb") as fh:
        saved = pickle.load(fh)
    if saved.get("settings") != settings:
        diff = sorted(k for k in set(settings) | set(saved.get("settings", {}))
                      if settings.get(k) != saved.get("settings", {}).get(k))
        raise InputError(f"{flag}: the checkpoint in {f.parent} was written with other settings "
                         f"(different: {', '.join(diff)})")
    return saved["state"]
