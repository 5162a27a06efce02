"""Running a fetal case: calibrate the unloaded geometry, run to periodic state, report.

The Table 8.4 diameters are loaded, time-averaged diameters, but a wall law needs the unloaded
reference area. :func:`run_case` therefore builds the network from estimated mean pressures (the
lumped circuit's mean-flow balance, :func:`venosus.fetal.network.mean_balance`), runs it to periodic
state, takes each vessel's cycle-mean pressure at its midpoint and rebuilds, until the cycle-mean
diameters match the targets (``calibration_tol``, relative); every iteration is reported. Each pass
starts from a uniform pressure near the slow HeR Windkessel's mean
(:func:`venosus.fetal.network.initial_pressure`, from the estimate, then from the previous pass).

Progress: a pass stops as soon as the cycle-to-cycle pressure change falls below ``tolerance_mmHg``
(usually well before ``max_cycles``), and the number of passes is not known in advance, so
:func:`run_case` reports *which* pass and cycle it is at (:class:`RunProgress`), not a fraction done.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from venosus.errors import ConvergenceError
from venosus.fetal.case import FetalCase, check_case
from venosus.fetal.network import build_network, initial_pressure, mean_balance, vessel_specs
from venosus.fetal.outputs import clinical_outputs, dv_waveform_features, last_cycle
from venosus.oned.simulation import RunResult, Simulation
from venosus.units import MMHG

CALIBRATION_TOL = 5e-3
CALIBRATION_MAXIT = 6


@dataclass
class FetalResult:
    """A fetal run: its case, the 1D run of the last calibration pass, the clinical ``outputs`` and DV
    waveform ``features`` of its last cycle, the calibration history, the network and the wall time (s)."""

    case: FetalCase
    result: RunResult
    outputs: dict
    features: dict
    calibration: list = field(default_factory=list)
    network: object = None
    wall_time_s: float = 0.0


@dataclass(frozen=True)
class RunProgress:
    """Where :func:`run_case` is: calibration pass (1-based), cycles simulated in it, and the passes done."""

    calibration_pass: int
    cycle: int
    max_cycles: int
    tolerance_mmHg: float
    passes_done: tuple = ()  # the calibration entries of the finished passes

    def describe(self) -> str:
        # short enough for an 80-column terminal next to a spinner and the elapsed time
        return (f"calibration pass {self.calibration_pass}, cycle {self.cycle} (periodic at change < "
                f"{self.tolerance_mmHg:g} mmHg)")


def _pass_progress(progress, case: FetalCase, history: list):
    """The Simulation.run callback (fraction of max_cycles) of one pass, as RunProgress reports."""
    if progress is None:
        return None
    done = tuple(history)
    n = len(history) + 1

    def report(fraction: float) -> None:
        progress(RunProgress(n, int(round(fraction * case.max_cycles)), case.max_cycles, case.tolerance_mmHg,
                             done))

    return report


def _mean_pressures(result: RunResult, case: FetalCase, names) -> dict[str, float]:
    out = {}
    for n in names:
        t, c = last_cycle(result.t, {"p": result.probes[f"mid_{n}"]["p"]}, case.period_s)
        out[n] = float(np.mean(c["p"]))  # uniform samples over one open period
    return out


def _cycle_mean(result: RunResult, case: FetalCase, probe: str, key: str) -> float:
    t, c = last_cycle(result.t, {key: result.probes[probe][key]}, case.period_s)
    return float(np.mean(c[key]))


def _diameter_errors(result: RunResult, case: FetalCase) -> dict[str, float]:
    """Relative error of the cycle-mean diameter at each vessel's midpoint against its target."""
    errs = {}
    for s in vessel_specs(case):
        t, c = last_cycle(result.t, {"A": result.probes[f"mid_{s.name}"]["A"]}, case.period_s)
        d = float(np.mean(2.0 * np.sqrt(c["A"] / np.pi)))
        errs[s.name] = d / (0.5 * (s.d_in + s.d_out)) - 1.0
    return errs


def run_case(case: FetalCase, progress=None, calibrate: bool = True) -> FetalResult:
    """Calibrate, run to periodic state and compute the clinical outputs.

    ``progress``, if given, is called with a :class:`RunProgress` after every simulated cycle.
    """
    check_case(case, case.name)
    t0 = time.perf_counter()
    names = [s.name for s in vessel_specs(case)]
    first = mean_balance(case)  # the first estimate: the lumped circuit's mean-flow balance
    p_mean, p_init = first.p, initial_pressure(case, first.q_lpv, first.p_uv)
    history = []
    for it in range(CALIBRATION_MAXIT if calibrate else 1):
        net, opts = build_network(case, p_mean, p_init)
        sim = Simulation(net, opts)
        res = sim.run(cycles=case.max_cycles, progress=_pass_progress(progress, case, history))
        errs = _diameter_errors(res, case)
        worst = max(abs(e) for e in errs.values())
        history.append({"iteration": it + 1, "cycles": res.summary["cycles"],
                        "periodic": res.summary["converged"], "max_diameter_error": worst})
        if not res.summary["converged"]:
            err = ConvergenceError(
                f"fetal case '{case.name}': no periodic state within {case.max_cycles} cycles (last "
                f"cycle-to-cycle change {res.summary['cycle_change_Pa'][-1] / MMHG:.3g} mmHg > "
                f"tolerance_mmHg = {case.tolerance_mmHg:g}); raise max_cycles", iterations=case.max_cycles,
                residual=res.summary["cycle_change_Pa"][-1])
            err.partial = _result(case, res, history, net, t0)
            raise err
        if not calibrate or worst < CALIBRATION_TOL:
            break
        p_mean = _mean_pressures(res, case, names)
        p_init = initial_pressure(case, _cycle_mean(res, case, "LPV", "q"), _cycle_mean(res, case, "IUV_in", "p"))
    else:
        raise ConvergenceError(f"fetal case '{case.name}': the geometry calibration did not reach "
                               f"{CALIBRATION_TOL:g} in {CALIBRATION_MAXIT} iterations (diameter error "
                               f"{worst:.3g})", iterations=CALIBRATION_MAXIT, residual=worst)
    return _result(case, res, history, net, t0)


def _result(case: FetalCase, res: RunResult, history: list, net, t0: float) -> FetalResult:
    """The clinical outputs of the last cycle of ``res`` (``periodic`` says whether it is periodic)."""
    outputs = clinical_outputs(res, case)
    outputs["cycles"] = res.summary["cycles"]
    outputs["periodic"] = bool(res.summary["converged"])
    outputs["calibration_iterations"] = len(history)
    outputs["mass_error_relative"] = res.summary["mass_error_relative"]
    features = dv_waveform_features(res, case)
    return FetalResult(case, res, outputs, features, history, net, time.perf_counter() - t0)
