"""Running a 1D network: state, probes, periodic runs and the stability watch.

:class:`Simulation` owns the state of one network and advances it with the compiled loop of
:mod:`venosus.oned.stepper`. It samples the probes on a uniform output grid (at most 1 ms apart) and
hands each row to an optional writer as it goes, so a run that stops on an error keeps what it had
computed. A run is either to ``t_end`` or for ``cycles`` periods; periodic runs report the
cycle-to-cycle change of probe pressure and stop early once it is below ``tolerance``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from venosus.errors import ConvergenceError, InputError, StabilityError
from venosus.oned import status, stepper
from venosus.oned.assembly import assemble
from venosus.oned.junctions import JUNCTION_MAXIT, JUNCTION_TOL
from venosus.oned.kernels import area_from_pressure, cfl_rate, update_pressure
from venosus.oned.network import Network, SolverOptions

#: bounds on one run (a choice): output rows held in memory (5e6 rows x 3 values per probe), and node
#: updates (2e11: about two hours on one core at 30 M node updates/s, README "Speed")
MAX_OUTPUT_ROWS = 5_000_000
MAX_NODE_UPDATES = 2e11


@dataclass
class RunResult:
    """Probe histories (SI) and the run summary."""

    t: np.ndarray
    probes: dict[str, dict[str, np.ndarray]]
    summary: dict = field(default_factory=dict)


class Simulation:
    """The state of one network and the means to advance it."""

    def __init__(self, net: Network, options: SolverOptions | None = None):
        self.net = net
        self.options = options or SolverOptions()
        self.a = assemble(net)
        a = self.a
        n = int(a.off[-1])
        self.A = a.A0.copy()
        self.q = np.zeros(n)
        self.p = np.zeros(n)
        self.dpdA = np.zeros(n)
        self._scratch = [np.zeros(n) for _ in range(6)]
        self._update_pressure()
        if self.options.initial_pressure is not None:
            self._set_uniform_pressure(self.options.initial_pressure)
        for b in range(len(a.bc_kind)):  # boundary states consistent with the initial state
            i = a.off[a.bc_vessel[b]] if a.bc_side[b] == 0 else a.off[a.bc_vessel[b] + 1] - 1
            a.bc_state[b, 0] = self.q[i] if a.bc_side[b] == 0 else -self.q[i]
            a.bc_state[b, 1] = self.p[i]
            a.bc_state[b, 2] = stepper.signal_value(a.bc_sig_kind[b], a.sig_data, a.bc_sig_off[b], 0.0)
        self.t = 0.0
        self.status = status.StepStatus()
        self._failed = False
        self._probe_nodes = self._locate_probes()
        self._pi = np.array([i for i, _ in self._probe_nodes.values()], dtype=np.int64)
        self._pw = np.array([w for _, w in self._probe_nodes.values()], dtype=float)

    # -- set-up ------------------------------------------------------------------------------------
    def _update_pressure(self) -> None:
        a = self.a
        for v in range(len(a.dz)):
            update_pressure(a.laws[v], a.par, a.tab, self.A, self.p, self.dpdA, a.off[v], a.off[v + 1])

    def _set_uniform_pressure(self, p0: float) -> None:
        a = self.a
        for v, vessel in enumerate(self.net.vessels):
            for i in range(a.off[v], a.off[v + 1]):
                A = area_from_pressure(a.laws[v], a.par, i, a.tab, p0, self.A[i])
                if not A > 0:
                    raise InputError(f"{self.net.source}: solver.initial_pressure: {p0:g} Pa has no "
                                     f"positive area on vessel '{vessel.name}' (its wall law)")
                self.A[i] = A
        self._update_pressure()

    def _locate_probes(self):
        idx = self.net.vessel_index()
        out = {}
        for probe in self.net.probes:
            v = idx[probe.vessel]
            n = self.net.vessels[v].nodes
            x = probe.fraction * (n - 1)
            j = min(int(math.floor(x)), n - 2)
            out[probe.name] = (self.a.off[v] + j, x - j)
        return out

    def plan(self, t_end: float | None = None, cycles: int | None = None):
        """``(t_end, cycles, period, n_cycle, n_out)`` of a run (see :meth:`run`), its size checked
        (:meth:`check_work`) before anything runs."""
        o = self.options
        cycles = cycles if cycles is not None else (o.cycles if t_end is None else None)
        t_end = t_end if t_end is not None else (o.t_end if cycles is None else None)
        period = o.period or self.signal_period()
        t0 = self.t
        if cycles is not None:
            if period is None:
                raise InputError(f"{self.net.source}: solver.period: a periodic run needs the period "
                                 f"(give solver.period, or use a periodic inflow table)")
            t_end = t0 + cycles * period
            n_cycle = max(1, round(period / o.output_interval))
            n_out = cycles * n_cycle
        elif t_end is None:
            raise InputError(f"{self.net.source}: solver: give t_end or cycles")
        elif not math.isfinite(t_end):
            raise InputError(f"{self.net.source}: t_end = {t_end!r} s: expected a finite time")
        elif not t_end > t0:
            raise InputError(f"{self.net.source}: t_end = {t_end:g} s is not after the current time "
                             f"{t0:g} s (t_end is absolute; cycles count from now)")
        else:
            n_cycle = None
            n_out = max(10, math.ceil((t_end - t0) / o.output_interval - 1e-9))
        self.check_work(t_end - t0, n_out)
        return t_end, cycles, period, n_cycle, n_out

    def check_work(self, span: float, n_out: int) -> None:
        """Refuse a run whose output rows or node updates cannot fit (estimated from the initial CFL step)."""
        a, o = self.a, self.options
        if n_out > MAX_OUTPUT_ROWS:
            raise InputError(f"{self.net.source}: {span:.4g} s of simulated time at output_interval "
                             f"{o.output_interval:g} s is {n_out:.3g} output rows; at most {MAX_OUTPUT_ROWS:.0e} "
                             f"(shorten t_end / cycles)")
        rate = max(cfl_rate(self.A, self.q, self.dpdA, a.off[v], a.off[v + 1], a.dz[v], self.net.blood.density,
                            a.deltas[v]) for v in range(len(a.dz)))
        dt = o.dt or (o.cfl / rate if rate > 0 else float("inf"))
        work = span / dt * self.nodes
        if work > MAX_NODE_UPDATES:
            raise InputError(f"{self.net.source}: {span:.4g} s of simulated time is about {span / dt:.3g} steps "
                             f"of {self.nodes} nodes ({work:.2g} node updates, the initial CFL step {dt:.3g} s); "
                             f"at most {MAX_NODE_UPDATES:.0e} (hours on one core: shorten t_end / cycles)")

    @property
    def nodes(self) -> int:
        return int(self.a.off[-1])

    # -- state queries -------------------------------------------------------------------------------
    def sample(self) -> dict[str, tuple[float, float, float]]:
        """(p, q, A) at every probe, linearly interpolated between the two nearest nodes."""
        out = {}
        for name, (i, w) in self._probe_nodes.items():
            out[name] = tuple((1 - w) * arr[i] + w * arr[i + 1] for arr in (self.p, self.q, self.A))
        return out

    def stored_volume(self) -> float:
        a = self.a
        return float(sum(a.dz[v] * (self.A[a.off[v]:a.off[v + 1]].sum()
                                    - 0.5 * (self.A[a.off[v]] + self.A[a.off[v + 1] - 1]))
                         for v in range(len(a.dz))))

    def vessel_state(self, name: str) -> dict[str, np.ndarray]:
        v = self.net.vessel_index()[name]
        s = slice(self.a.off[v], self.a.off[v + 1])
        return {"z": self.net.vessels[v].z(), "A": self.A[s].copy(), "q": self.q[s].copy(),
                "p": self.p[s].copy()}

    # -- time stepping -------------------------------------------------------------------------------
    def advance(self, t_stop: float = math.inf, max_steps: int = 2 ** 62, out_t=None, out_rows=None,
                out_k=None) -> None:
        """Advance until ``t >= t_stop`` or by ``max_steps`` steps, filling the probe rows whose
        output times are passed (``out_t``, ``out_rows``, counter ``out_k``); raise on instability."""
        if self._failed:
            raise StabilityError(f"{self.net.source}: this simulation stopped on an error at t = "
                                 f"{self.t:.6g} s and its boundary states are not consistent; start a new one")
        a, o = self.a, self.options
        Ah, qh, ph, dpdAh, A1, q1 = self._scratch
        if out_t is None:
            out_t, out_rows, out_k = np.zeros(0), np.zeros((0, 3 * len(self._pi))), np.zeros(1, np.int64)
        self.t = stepper.advance(
            a.off, a.dz, a.laws, a.par, a.tab, self.A, self.q, self.p, self.dpdA, Ah, qh, ph, dpdAh,
            A1, q1, a.bc_kind, a.bc_vessel, a.bc_side, a.bc_par, a.bc_state, a.bc_sig_kind,
            a.bc_sig_off, a.sig_data, a.bc_vol, a.j_off, a.j_vessel, a.j_side, a.j_dx, self.net.blood.density,
            a.deltas, a.frics, o.cfl, o.dt or 0.0, o.characteristic_passes, self.t, t_stop, max_steps,
            self.status.info, self.status.fval, self._pi, self._pw, out_t, out_rows, out_k)
        if self.status.code != status.OK:
            self._failed = True
            self._raise()

    def _raise(self) -> None:
        s = self.status
        code, v, node, k, t, val = s.code, s.vessel, s.node, s.junction, s.time, s.value
        name = self.net.vessels[v].name if code in (status.NAN_OR_AREA, status.SUPERSONIC,
                                                     status.INVERSION) else ""
        s.clear()
        if code == status.JUNCTION:
            ends = ", ".join(map(str, self.net.junctions[k]))
            raise ConvergenceError(f"junction {k} [{ends}]: Newton did not converge at t = {t:.6g} s "
                                   f"(scaled residual {val:.3g} > {JUNCTION_TOL:g} after at most "
                                   f"{JUNCTION_MAXIT} safeguarded iterations)", residual=val)
        if code == status.CFL:
            v, node = self._fastest_node()
            raise StabilityError(f"vessel '{self.net.vessels[v].name}', node {node}: CFL number {val:.3g} > 1 "
                                 f"at t = {t:.6g} s with the fixed time step dt = {self.options.dt:g} s: "
                                 f"reduce solver.dt or drop it to use solver.cfl")
        if code == status.SUPERSONIC:
            raise StabilityError(f"vessel '{name}', node {node}: flow became supercritical "
                                 f"(|v| >= wave speed) at t = {t:.6g} s")
        if code == status.INVERSION:
            raise StabilityError(f"vessel '{name}', node {node}: pressure {val:.6g} Pa at t = {t:.6g} s "
                                 f"has no positive area under the wall law")
        raise StabilityError(f"vessel '{name}', node {node}: non-positive area or NaN "
                             f"(A = {val:.6g}) at t = {t:.6g} s: the run became unstable")

    def _fastest_node(self) -> tuple[int, int]:
        """(vessel, node) with the largest |lambda| / dz (Eq. 9.15a), where the CFL limit binds."""
        a = self.a
        best, where = -1.0, (0, 0)
        for v in range(len(a.dz)):
            s = slice(a.off[v], a.off[v + 1])
            A, q, d = self.A[s], self.q[s], self.dpdA[s]
            delta = a.deltas[v]
            u = q / A
            rate = (np.abs(delta * u) + np.sqrt(A * d / self.net.blood.density
                                                + delta * (delta - 1.0) * u * u)) / a.dz[v]
            k = int(np.argmax(rate))
            if rate[k] > best:
                best, where = float(rate[k]), (v, k)
        return where

    def run(self, t_end: float | None = None, cycles: int | None = None, writer=None,
            progress=None) -> RunResult:
        """Run to ``t_end`` or for ``cycles`` periods (defaults from the solver options).

        Probe rows are sampled every ``output_interval`` (an integer fraction of the period in
        periodic runs) and handed to ``writer.row(t, values)`` as they are computed.
        """
        o = self.options
        t0 = self.t
        t_end, cycles, period, n_cycle, n_out = self.plan(t_end, cycles)
        times = np.linspace(t0, t_end, n_out + 1)
        self.status.reset_run_statistics()
        names = list(self._probe_nodes)
        rows = np.full((n_out + 1, 3 * len(names)), np.nan)
        rows[0] = [x for n in names for x in self.sample()[n]]
        k_next = np.ones(1, dtype=np.int64)
        vol0 = self.stored_volume()
        vol_b0 = self.a.bc_vol.copy()
        steps0 = self.status.steps
        changes, converged, done_cycles = [], None, 0
        wall0 = time.perf_counter()
        chunk = n_cycle if n_cycle else max(1, n_out // 50)
        if writer is not None:
            writer.row(times[0], rows[0])
        last = n_out
        written = 1
        try:
            while written <= n_out:
                target = min(written + chunk - 1, n_out) if not n_cycle else min(
                    (written // n_cycle + 1) * n_cycle, n_out)
                try:
                    self.advance(times[target], out_t=times, out_rows=rows, out_k=k_next)
                finally:  # also on a failure: every row computed before it reaches the writer
                    filled = int(k_next[0])
                    if writer is not None:
                        for k in range(written, filled):
                            writer.row(times[k], rows[k])
                    written = filled
                if progress is not None:
                    progress(min(1.0, (written - 1) / n_out))
                while n_cycle and (done_cycles + 1) * n_cycle <= written - 1:
                    done_cycles += 1
                    k = done_cycles * n_cycle
                    if done_cycles >= 2 and names:
                        pa = rows[k - n_cycle + 1:k + 1, 0::3]
                        pb = rows[k - 2 * n_cycle + 1:k - n_cycle + 1, 0::3]
                        changes.append(float(np.max(np.abs(pa - pb))))
                        if o.tolerance is not None and changes[-1] < o.tolerance:
                            converged, last = True, k
                            break
                if converged:
                    break
        finally:
            if writer is not None:
                writer.flush()
        if n_cycle and converged is None and o.tolerance is not None:
            converged = False
        wall = time.perf_counter() - wall0
        steps = self.status.steps - steps0
        dv = self.a.bc_vol - vol_b0
        t_out = times[:last + 1]
        res = RunResult(t_out, {n: {"p": rows[:last + 1, 3 * j], "q": rows[:last + 1, 3 * j + 1],
                                    "A": rows[:last + 1, 3 * j + 2]} for j, n in enumerate(names)})
        stored = self.stored_volume() - vol0
        net_in = float(dv[:, 0].sum())
        res.summary = {
            "t_end": float(t_out[-1]), "t_state": float(self.t), "steps": steps,
            "dt": float((self.t - t0) / max(steps, 1)),
            "dt_min": self.status.dt_min, "dt_max": self.status.dt_max,
            "nodes": self.nodes, "vessels": len(self.net.vessels),
            "wall_time_s": wall, "node_updates_per_s": steps * self.nodes / wall if wall > 0 else None,
            "volume_in_m3": float(dv[:, 1].sum()), "volume_out_m3": float(dv[:, 2].sum()),
            "net_volume_in_m3": net_in, "stored_volume_change_m3": stored,
            "mass_error_relative": (net_in - stored) / max(float(dv[:, 1].sum()), 1e-300),
            "cycles": done_cycles if n_cycle else None, "period_s": period if n_cycle else None,
            "cycle_change_Pa": changes, "converged": converged,
            "junction_newton_max_iterations": self.status.junction_iterations_max,
            "junction_residual_max": self.status.junction_residual_max,
        }
        return res

    def signal_period(self) -> float | None:
        """The common period of the periodic boundary signals, if any (they must agree)."""
        found = {}
        for end, spec in self.net.boundaries:
            for attr in ("signal", "p0", "q0"):
                period = getattr(getattr(spec, attr, None), "period", None)
                if period:
                    found[str(end)] = float(period)
        if not found:
            return None
        periods = sorted(set(found.values()))
        if periods[-1] - periods[0] > 1e-9 * periods[-1]:
            listing = ", ".join(f"{k}: {v:g} s" for k, v in found.items())
            raise InputError(f"{self.net.source}: the periodic boundary signals have different periods "
                             f"({listing}); give solver.period")
        return periods[0]

