"""Running a 1D network: state, probes, periodic runs and the stability watch.

:class:`Simulation` owns the state of one network and advances it with the compiled loop of
:mod:`venosus.oned.stepper`. It samples the probes on a uniform output grid (at most 1 ms apart) and
hands each row to an optional writer as it goes, so a run that stops on an error keeps what it had
computed. A run is either to ``t_end`` or for ``cycles`` periods; periodic runs report the
cycle-to-cycle change of probe pressure and stop early once it is below ``tolerance``. With a field
sink, the whole state is also sampled every ``field_interval`` (:mod:`venosus.oned.fields`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from venosus.errors import InputError, StabilityError
from venosus.oned import fields as field_output
from venosus.oned import run_plan, status, stepper, stops
from venosus.oned.assembly import assemble
from venosus.oned.kernels import area_from_pressure, cfl_rate, update_pressure
from venosus.oned.network import Network, SolverOptions
from venosus.oned.run_plan import MAX_NODE_UPDATES, MAX_OUTPUT_ROWS  # noqa: F401  (the bounds, here before)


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

    def plan(self, t_end: float | None = None, cycles: int | None = None, field_interval: float | None = None):
        """``(t_end, cycles, period, n_cycle, n_out)`` of a run (see :meth:`run`), its size checked
        (:meth:`check_work`, with whole fields every ``field_interval`` s if given) before anything runs."""
        return run_plan.plan(self, t_end, cycles, field_interval)

    def check_work(self, span: float, n_out: int, field_times: int = 0, field_interval: float | None = None) -> None:
        """Refuse a run whose output rows, field data or node updates cannot fit (:func:`run_plan.check_work`)."""
        run_plan.check_work(self, span, n_out, field_times, field_interval)

    def step_estimate(self) -> float:
        """The next time step (s): the fixed ``dt``, or the CFL step of the current state."""
        a, o = self.a, self.options
        if o.dt:
            return float(o.dt)
        rate = max(cfl_rate(self.A, self.q, self.dpdA, a.off[v], a.off[v + 1], a.dz[v], self.net.blood.density,
                            a.deltas[v]) for v in range(len(a.dz)))
        return o.cfl / rate if rate > 0 else float("inf")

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
                out_k=None, probes=None) -> None:
        """Advance until ``t >= t_stop`` or by ``max_steps`` steps, filling the probe rows whose
        output times are passed (``out_t``, ``out_rows``, counter ``out_k``); raise on instability.
        ``probes``: ``(nodes, weights)`` to sample instead of the network's probes."""
        if self._failed:
            raise StabilityError(f"{self.net.source}: this simulation stopped on an error at t = "
                                 f"{self.t:.6g} s and its boundary states are not consistent; start a new one")
        a, o = self.a, self.options
        Ah, qh, ph, dpdAh, A1, q1 = self._scratch
        pi, pw = probes if probes is not None else (self._pi, self._pw)
        if out_t is None:
            out_t, out_rows, out_k = np.zeros(0), np.zeros((0, 3 * len(pi))), np.zeros(1, np.int64)
        self.t = stepper.advance(
            a.off, a.dz, a.laws, a.par, a.tab, self.A, self.q, self.p, self.dpdA, Ah, qh, ph, dpdAh,
            A1, q1, a.bc_kind, a.bc_vessel, a.bc_side, a.bc_par, a.bc_state, a.bc_sig_kind,
            a.bc_sig_off, a.sig_data, a.bc_vol, a.j_off, a.j_vessel, a.j_side, a.j_dx, self.net.blood.density,
            a.deltas, a.frics, o.cfl, o.dt or 0.0, o.characteristic_passes, self.t, t_stop, max_steps,
            self.status.info, self.status.fval, pi, pw, out_t, out_rows, out_k)
        if self.status.code != status.OK:
            self._failed = True
            self._raise()

    def _raise(self) -> None:
        raise stops.stop_error(self)

    def run(self, t_end: float | None = None, cycles: int | None = None, writer=None,
            progress=None, fields=None, field_interval: float | None = None) -> RunResult:
        """Run to ``t_end`` or for ``cycles`` periods (defaults from the solver options).

        Probe rows are sampled every ``output_interval`` (an integer fraction of the period in
        periodic runs) and handed to ``writer.row(t, values)`` as they are computed. With ``fields``
        (e.g. a :class:`~venosus.oned.results_file.ResultsWriter`), the state at every node is handed
        to ``fields.append(t, state)`` every ``field_interval`` s (default
        :data:`~venosus.oned.fields.DEFAULT_FIELD_INTERVAL`, rounded to a multiple of the output
        interval) and ``fields.flush()`` is called after each chunk of the run.
        """
        o = self.options
        t0 = self.t
        if fields is not None and field_interval is None:
            field_interval = field_output.DEFAULT_FIELD_INTERVAL
        t_end, cycles, period, n_cycle, n_out = self.plan(t_end, cycles, field_interval if fields else None)
        times = np.linspace(t0, t_end, n_out + 1)
        sampler = None
        if fields is not None:
            idx = field_output.field_indices(n_out, (t_end - t0) / n_out, field_interval, self.net.source)
            sampler = field_output.FieldSampler(self, times, idx, fields)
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
        if sampler is not None:
            sampler.start()
        last = n_out
        written = 1
        try:
            while written <= n_out:
                target = min(written + chunk - 1, n_out) if not n_cycle else min(
                    (written // n_cycle + 1) * n_cycle, n_out)
                try:
                    if sampler is None:
                        self.advance(times[target], out_t=times, out_rows=rows, out_k=k_next)
                    else:
                        sampler.advance(target, rows, k_next)
                finally:  # also on a failure: every row computed before it reaches the writers
                    filled = int(k_next[0])
                    if writer is not None:
                        for k in range(written, filled):
                            writer.row(times[k], rows[k])
                    written = filled
                    if fields is not None:
                        fields.flush()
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
            if sampler is not None:
                sampler.finish()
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
            "field_times": sampler.written if sampler else None,
            "field_interval_s": sampler.interval if sampler else None,
            "field_times_missed": sampler.missed if sampler else None,
            "probe_rows_missed": sampler.rows_missed if sampler else None,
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

