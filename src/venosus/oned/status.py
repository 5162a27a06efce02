"""The status of the compiled 1D time loop (:func:`venosus.oned.stepper.advance`), by name.

The kernel reports through two arrays, ``info`` (int64) and ``fval`` (float), whose slots are named
by the constants below; :class:`StepStatus` holds them and reads them by name::

    I_STATUS             stop code: OK, NAN_OR_AREA, JUNCTION, CFL, SUPERSONIC or INVERSION
    I_VESSEL, I_NODE     vessel and node (within the vessel) of a stop on a vessel
    I_JUNCTION           junction of a JUNCTION stop
    I_STEPS              steps taken, summed over calls
    I_JUNCTION_ITERS     most Newton iterations of any junction solve       (run statistic)
    F_TIME               time of the stop (of the failed step, or the last good one)
    F_VALUE              the offending value: A, p, CFL number or Newton residual
    F_DT_MIN, F_DT_MAX   smallest and largest time step (start: inf, 0)    (run statistics)
    F_JUNCTION_RESIDUAL  largest final scaled junction residual             (run statistic)

The location, time and value slots are written only on a stop; the others accumulate.
"""

from __future__ import annotations

import numpy as np

OK, NAN_OR_AREA, JUNCTION, CFL, SUPERSONIC, INVERSION = 0, 1, 2, 3, 4, 5
I_STATUS, I_VESSEL, I_NODE, I_JUNCTION, I_STEPS, I_JUNCTION_ITERS, N_INFO = 0, 1, 2, 3, 4, 5, 6
F_TIME, F_VALUE, F_DT_MIN, F_DT_MAX, F_JUNCTION_RESIDUAL, N_FVAL = 0, 1, 2, 3, 4, 5


class StepStatus:
    """The ``info``/``fval`` arrays of :func:`advance` (pass ``status.info, status.fval``), by name."""

    def __init__(self) -> None:
        self.info = np.zeros(N_INFO, dtype=np.int64)
        self.fval = np.zeros(N_FVAL)
        self.fval[F_DT_MIN] = np.inf

    def reset_run_statistics(self) -> None:
        """Restart the per-run statistics (time-step range, junction iterations and residual)."""
        self.fval[F_DT_MIN], self.fval[F_DT_MAX], self.fval[F_JUNCTION_RESIDUAL] = np.inf, 0.0, 0.0
        self.info[I_JUNCTION_ITERS] = 0

    def clear(self) -> None:
        """Reset the stop code to OK (the location, time and value of the last stop stay)."""
        self.info[I_STATUS] = OK

    code = property(lambda self: int(self.info[I_STATUS]), doc="Stop code (OK when none).")
    vessel = property(lambda self: int(self.info[I_VESSEL]), doc="Vessel of the stop.")
    node = property(lambda self: int(self.info[I_NODE]), doc="Node of the stop, within its vessel.")
    junction = property(lambda self: int(self.info[I_JUNCTION]), doc="Junction of a JUNCTION stop.")
    steps = property(lambda self: int(self.info[I_STEPS]), doc="Steps taken, over all calls.")
    junction_iterations_max = property(lambda self: int(self.info[I_JUNCTION_ITERS]),
                                       doc="Most Newton iterations of a junction solve this run.")
    time = property(lambda self: float(self.fval[F_TIME]), doc="Time of the stop.")
    value = property(lambda self: float(self.fval[F_VALUE]), doc="The offending value of the stop.")
    dt_min = property(lambda self: float(self.fval[F_DT_MIN]), doc="Smallest time step this run.")
    dt_max = property(lambda self: float(self.fval[F_DT_MAX]), doc="Largest time step this run.")
    junction_residual_max = property(lambda self: float(self.fval[F_JUNCTION_RESIDUAL]),
                                     doc="Largest final scaled junction residual this run.")
