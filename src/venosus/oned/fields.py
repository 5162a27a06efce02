"""Whole-field output of a 1D run: p, q and A at every node at a subset of the probe output times.

The compiled loop (:func:`venosus.oned.stepper.advance`) samples only its probes, every step. Sampling
every node every step would cost about a quarter of a step; instead :class:`FieldSampler` splits the
run around each field time ``t_f``: plain calls up to a few steps before ``t_f``, then one short call
(two to four steps) whose probe list is extended by every node of the network (weight 0 on the
node's neighbour), so the loop interpolates the whole state in time at ``t_f`` exactly as it does a
probe. The kernel is unchanged, the steps are the same as without fields (a run split into calls is
bit-for-bit the run in one call), and a node's field value equals a probe placed on that node.

The field times are every ``stride``-th probe output time (``stride = round(field_interval /
output interval)``) and the last one; the rows go to a sink with ``append(t, state)`` (``state``:
``(nodes, 3)``, columns p, q, A; a view valid during the call only) and ``flush()``.
"""

from __future__ import annotations

import math

import numpy as np

from venosus.errors import InputError

#: the default field interval (s): 100 states per second, about 21 MB per simulated second for ADAN56
DEFAULT_FIELD_INTERVAL = 0.01
#: the approach: a plain call ends ``LEAD`` mean steps before a field time while more than ``LEAD + 1``
#: are left; the extended call then covers the last few steps. A step more than ``LEAD`` times the
#: mean of the steps before it could jump over a field time (its row is then NaN, counted)
LEAD = 3.0
#: the extended call's output rows reach this many mean steps past the field time (a step that passes
#: more leaves those probe rows NaN, counted)
HEADROOM = 16.0
#: bound on the field data of one run (bytes, a choice: a file that fits in a workstation's memory)
MAX_FIELD_BYTES = 4e9


def field_indices(n_out: int, dt_out: float, field_interval: float, source: str = "") -> np.ndarray:
    """Indices into the ``n_out + 1`` output times of the field times: every ``stride``-th one and the last."""
    stride = _checked_stride(dt_out, field_interval, source)
    idx = np.arange(0, n_out + 1, stride, dtype=np.int64)
    return idx if idx[-1] == n_out else np.append(idx, n_out)


def field_count(n_out: int, dt_out: float, field_interval: float, source: str = "") -> int:
    """``len(field_indices(...))``, without making them (a run's size is checked before it is planned)."""
    stride = _checked_stride(dt_out, field_interval, source)
    return n_out // stride + 1 + (1 if n_out % stride else 0)


def _checked_stride(dt_out: float, field_interval: float, source: str) -> int:
    if not (math.isfinite(field_interval) and field_interval > 0):
        raise InputError(f"{source}: field interval {field_interval!r} s (--field-interval): expected a "
                         f"finite time > 0")
    if field_interval < dt_out * (1 - 1e-9):
        raise InputError(f"{source}: field interval {field_interval:g} s (--field-interval) is shorter than "
                         f"the probe output interval {dt_out:.6g} s (fields are stored at probe output "
                         f"times): give at least {dt_out:.6g} s")
    return field_stride(dt_out, field_interval)


def field_stride(dt_out: float, field_interval: float) -> int:
    """Output times per field time; ``field_stride * dt_out`` is the field interval used."""
    return max(1, round(field_interval / dt_out))


def field_bytes(n_fields: int, nodes: int) -> int:
    """Size of the field data (float64 p, q, A at every node)."""
    return int(n_fields) * int(nodes) * 3 * 8


class FieldSampler:
    """Advance a :class:`~venosus.oned.simulation.Simulation` over its output times, filling the probe
    rows as :meth:`Simulation.advance` does and handing the whole state at each field time to ``sink``."""

    def __init__(self, sim, times: np.ndarray, indices: np.ndarray, sink):
        self.sim, self.times, self.indices, self.sink = sim, times, indices, sink
        n = sim.nodes
        nodes = np.arange(n, dtype=np.int64)
        weights = np.zeros(n)
        nodes[-1], weights[-1] = n - 2, 1.0  # the last node, read as the end of the segment before it
        self.npr = len(sim._pi)
        self.probe_i = np.concatenate([sim._pi, nodes])
        self.probe_w = np.concatenate([sim._pw, weights])
        self.next = 0         #: the next field time (position in ``indices``)
        self.written = 0      #: field times handed to the sink
        self.missed = 0       #: field times a step jumped over (NaN rows; never seen in practice)
        self.rows_missed = 0  #: probe output times a step jumped over (NaN rows; never seen in practice)
        self.dt_est = sim.step_estimate()
        self._window = np.empty((0, 3 * (self.npr + n)))
        self._wk = np.zeros(1, dtype=np.int64)
        self.dt_out = float(times[1] - times[0]) if len(times) > 1 else 0.0

    @property
    def interval(self) -> float:
        """The field interval actually used (s)."""
        if len(self.indices) < 2:
            return float("nan")
        return float(self.times[self.indices[1]] - self.times[self.indices[0]])

    def start(self) -> None:
        """The field row at the first output time: the current state."""
        if self.next < len(self.indices) and self.indices[self.next] == 0:
            self._emit(self.times[0], self._state())
            self.next += 1

    def advance(self, target: int, rows: np.ndarray, k_next: np.ndarray) -> None:
        """Advance to ``times[target]``: probe rows into ``rows`` (next one ``k_next[0]``), field rows to the
        sink (also those of field times just after ``times[target]``, which its last step could pass)."""
        t_stop = self.times[target]
        while self.next < len(self.indices):
            kf = int(self.indices[self.next])
            if kf > target and self.times[kf] - t_stop > LEAD * self.dt_est:
                break  # far enough: the last step to t_stop cannot jump over it
            self._field_at(kf, rows, k_next)  # moves self.next on
        self._plain(t_stop, rows, k_next)

    def finish(self) -> None:
        """At the end of a run: field times the last step passed without a sample get NaN rows."""
        while self.next < len(self.indices) and self.times[self.indices[self.next]] <= self.sim.t:
            self.missed += 1
            self._emit(self.times[self.indices[self.next]], np.full((self.sim.nodes, 3), np.nan))
            self.next += 1

    # -- internals ----------------------------------------------------------------------------------
    def _plain(self, t_stop: float, rows, k_next) -> None:
        sim = self.sim
        t0, s0 = sim.t, sim.status.steps
        try:
            sim.advance(t_stop, out_t=self.times, out_rows=rows, out_k=k_next)
        finally:
            if sim.status.steps > s0:
                self.dt_est = (sim.t - t0) / (sim.status.steps - s0)

    def _field_at(self, kf: int, rows, k_next) -> None:
        """Advance just past field time ``times[kf]``, handing its row and those of any later field
        times the last steps passed to the sink."""
        sim, times = self.sim, self.times
        t_f = times[kf]
        while t_f - sim.t > (LEAD + 1) * self.dt_est:
            self._plain(t_f - LEAD * self.dt_est, rows, k_next)
        if sim.t >= t_f:  # a step far longer than the recent ones jumped over t_f
            if sim.t == t_f:
                self._emit(t_f, self._state())
            else:
                self.missed += 1
                self._emit(t_f, np.full((sim.nodes, 3), np.nan))
            self.next += 1
            return
        k0 = int(k_next[0])
        # the window: the output times up to t_f, and those a last step up to HEADROOM mean steps passes
        headroom = max(0, math.ceil(HEADROOM * self.dt_est / self.dt_out) + 2) if self.dt_out > 0 else 2
        hi = min(len(times), kf + 1 + headroom)
        if self._window.shape[0] < hi - k0:
            self._window = np.empty((hi - k0, self._window.shape[1]))
        win, wk = self._window[:hi - k0], self._wk
        wk[0] = 0
        t0, s0 = sim.t, sim.status.steps
        try:
            sim.advance(t_f, out_t=times[k0:hi], out_rows=win, out_k=wk, probes=(self.probe_i, self.probe_w))
        finally:  # also on a failure: the rows computed reach the probe rows and the sink
            m = int(wk[0])
            rows[k0:k0 + m] = win[:m, :3 * self.npr]
            k_next[0] = k0 + m
            while self.next < len(self.indices) and self.indices[self.next] - k0 < m:  # steps longer
                j = int(self.indices[self.next]) - k0  # than the field interval pass several
                self._emit(times[k0 + j], win[j, 3 * self.npr:].reshape(sim.nodes, 3))
                self.next += 1
            if sim.status.steps > s0:
                self.dt_est = (sim.t - t0) / (sim.status.steps - s0)
        if hi < len(times) and times[hi] <= sim.t:  # the last step passed the window (never seen):
            skip = int(np.searchsorted(times, sim.t, side="right"))  # those probe rows stay NaN
            self.rows_missed += skip - int(k_next[0])
            k_next[0] = skip

    def _state(self) -> np.ndarray:
        return np.stack([self.sim.p, self.sim.q, self.sim.A], axis=1)

    def _emit(self, t: float, state: np.ndarray) -> None:
        self.sink.append(float(t), state)
        self.written += 1
