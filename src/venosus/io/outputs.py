"""Output places checked before any computation, and writes that fail with a one-line message.

A command calls :func:`output_dir` (a folder of results) or :func:`output_file` (one result file)
on its ``--out`` before it computes, so a place that cannot be written is refused at once (exit
status 2) instead of losing the work in a traceback at the end. :func:`written` wraps the final
writes: an ``OSError`` there becomes an :class:`~venosus.errors.OutputError` naming the file.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from venosus.errors import InputError, OutputError


def _probe(folder: Path, flag: str, shown: str) -> None:
    """Create and remove a file in ``folder`` (``os.access`` says yes to root for any folder)."""
    try:
        fd, name = tempfile.mkstemp(prefix=".venosus-probe-", dir=folder)
        os.close(fd)
        os.unlink(name)
    except OSError as exc:
        raise InputError(f"{flag} {shown}: cannot write in {folder}: {exc.strerror}") from None


def output_dir(path, flag: str = "--out", files: tuple[str, ...] = ()) -> Path:
    """Make sure ``path`` is (or can become) a writable folder whose result ``files`` can be written.

    Refused: an existing path that is not a folder (a file, ``/dev/null``), a folder that cannot be
    created or written, and a result file name that exists there as a folder.
    """
    shown = str(path)
    if not shown.strip():
        raise InputError(f"{flag} '': expected the path of an output folder")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{flag} {shown}: exists and is not a folder (expected an output folder)")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{flag} {shown}: cannot create the output folder: {exc.strerror}") from None
    _probe(p, flag, shown)
    for name in files:
        if (p / name).is_dir():
            raise InputError(f"{flag} {shown}: {p / name} is a folder, so the result file {name} cannot be written")
    return p


def output_file(path, flag: str = "--out") -> Path:
    """Make sure the result file ``path`` can be written (its folder is created if missing)."""
    shown = str(path)
    if not shown.strip():
        raise InputError(f"{flag} '': expected the path of an output file")
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{flag} {shown}: is a folder (expected a file name)")
    if p.exists() and not p.is_file():
        return p  # a device such as /dev/null or a pipe: the user's choice
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{flag} {shown}: cannot create the folder {p.parent}: {exc.strerror}") from None
    _probe(p.parent, flag, shown)
    return p


@contextlib.contextmanager
def written(path, done: list[str] | None = None):
    """``with written(path): ...write path...``: an OSError becomes a one-line :class:`OutputError`
    that names ``path`` and the files already written (``done``)."""
    try:
        yield Path(path)
    except OSError as exc:
        kept = f"; written before it: {', '.join(done)}" if done else ""
        raise OutputError(f"could not write {path}: {exc.strerror or exc}{kept}") from None
