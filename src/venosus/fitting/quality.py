"""Is a fit converged in the sense a user needs: does the model reproduce the data?

An optimiser can stop "successfully" at parameters that do not describe the data at all (e.g. data
without the exponential stiffening of a vein). :func:`assess` accepts a fit only when the RMS
pressure residual is small against the pressure range of the data, at most :data:`MAX_RELATIVE_RMS`.
The bound is a choice: above the worst ratio of the thesis' own fits (Table 6.1, eps = 1.4 mmHg over
0-12 mmHg, 0.12), below the 0.5 of a model that only reproduces the mean pressure.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from venosus.units import MMHG

MAX_RELATIVE_RMS = 0.2


def assess(result, data) -> tuple[object, str | None]:
    """``(result, None)`` if the fit describes ``data``; otherwise ``(result with converged = False,
    the reason)``."""
    span = float(np.max(data.p) - np.min(data.p))
    rel = result.rms_pressure_Pa / span if span > 0 else float("inf")
    info = {**result.info, "relative_rms": rel, "max_relative_rms": MAX_RELATIVE_RMS}
    if result.converged and rel <= MAX_RELATIVE_RMS:
        return dataclasses.replace(result, info=info), None
    reason = (f"the fit does not describe the data: RMS pressure residual {result.rms_pressure_Pa / MMHG:.3g} mmHg "
              f"is {rel:.0%} of the data's pressure range {span / MMHG:.3g} mmHg (at most "
              f"{MAX_RELATIVE_RMS:.0%} is accepted)") if result.converged else "the optimiser did not converge"
    return dataclasses.replace(result, converged=False, info=info), reason
