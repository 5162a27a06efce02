"""The 1D compliant-vessel network model of thesis chapter 9.

Modules, one concept each: :mod:`~venosus.oned.wall_laws` (p(A) laws), :mod:`~venosus.oned.signals`
(boundary signals), :mod:`~venosus.oned.network` (the graph), :mod:`~venosus.oned.config` and
:mod:`~venosus.oned.openbf` (readers), :mod:`~venosus.oned.kernels` (MacCormack interior and
characteristics), :mod:`~venosus.oned.boundaries`, :mod:`~venosus.oned.junctions`,
:mod:`~venosus.oned.stepper` (the compiled time loop), :mod:`~venosus.oned.simulation` (runs, probes,
periodic state), :mod:`~venosus.oned.analysis` (wave separation, reflection, impedance).

Compiled kernels are cached on disk. numba keys its cache on each function's own file only, so a
change in a kernel that another file's function inlines would reuse stale machine code; the cache
directory is therefore keyed on a hash of all the 1D sources.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


def _cache_dir() -> str:
    here = Path(__file__).parent
    h = hashlib.sha256()
    for f in sorted(here.glob("*.py")):
        h.update(f.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "venosus" / "numba"
    return str(base / h.hexdigest()[:16])


if not os.environ.get("NUMBA_CACHE_DIR"):
    import numba.core.config as _numba_config

    _numba_config.CACHE_DIR = _cache_dir()
