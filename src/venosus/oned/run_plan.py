"""Before a run: its output grid, and its size checked against the bounds (a run that cannot fit is
refused with a one-line :class:`~venosus.errors.InputError` before anything is computed or written)."""

from __future__ import annotations

import math

from venosus.errors import InputError
from venosus.oned import fields as field_output

#: bounds on one run (a choice): output rows held in memory (5e6 rows x 3 values per probe), and node
#: updates (2e11: about two hours on one core at 30 M node updates/s, README "Speed"); the field data
#: bound is :data:`venosus.oned.fields.MAX_FIELD_BYTES`
MAX_OUTPUT_ROWS = 5_000_000
MAX_NODE_UPDATES = 2e11


def plan(sim, t_end: float | None = None, cycles: int | None = None, field_interval: float | None = None):
    """``(t_end, cycles, period, n_cycle, n_out)`` of a run of ``sim`` (see ``Simulation.run``), its
    size checked (:func:`check_work`, with whole fields every ``field_interval`` s if given)."""
    o, source = sim.options, sim.net.source
    cycles = cycles if cycles is not None else (o.cycles if t_end is None else None)
    t_end = t_end if t_end is not None else (o.t_end if cycles is None else None)
    period = o.period or sim.signal_period()
    t0 = sim.t
    if cycles is not None:
        if period is None:
            raise InputError(f"{source}: solver.period: a periodic run needs the period "
                             f"(give solver.period, or use a periodic inflow table)")
        t_end = t0 + cycles * period
        n_cycle = max(1, round(period / o.output_interval))
        n_out = cycles * n_cycle
    elif t_end is None:
        raise InputError(f"{source}: solver: give t_end or cycles")
    elif not math.isfinite(t_end):
        raise InputError(f"{source}: t_end = {t_end!r} s: expected a finite time")
    elif not t_end > t0:
        raise InputError(f"{source}: t_end = {t_end:g} s is not after the current time "
                         f"{t0:g} s (t_end is absolute; cycles count from now)")
    else:
        n_cycle = None
        n_out = max(10, math.ceil((t_end - t0) / o.output_interval - 1e-9))
    n_fields = 0
    if field_interval is not None:
        n_fields = field_output.field_count(n_out, (t_end - t0) / n_out, field_interval, source)
    check_work(sim, t_end - t0, n_out, n_fields, field_interval)
    return t_end, cycles, period, n_cycle, n_out


def check_work(sim, span: float, n_out: int, field_times: int = 0, field_interval: float | None = None) -> None:
    """Refuse a run whose output rows, field data or node updates cannot fit (the node updates
    estimated from the initial CFL step)."""
    o, source, nodes = sim.options, sim.net.source, sim.nodes
    if n_out > MAX_OUTPUT_ROWS:
        raise InputError(f"{source}: {span:.4g} s of simulated time at output_interval "
                         f"{o.output_interval:g} s is {n_out:.3g} output rows; at most {MAX_OUTPUT_ROWS:.0e} "
                         f"(shorten t_end / cycles)")
    size = field_output.field_bytes(field_times, nodes)
    if size > field_output.MAX_FIELD_BYTES:
        raise InputError(f"{source}: whole fields every {field_interval:g} s (--field-interval) over {span:.4g} s "
                         f"are {field_times} states of {nodes} nodes, {size / 1e9:.3g} GB; at most "
                         f"{field_output.MAX_FIELD_BYTES / 1e9:g} GB (give a longer field interval, or shorten "
                         f"t_end / cycles)")
    dt = sim.step_estimate()
    work = span / dt * nodes
    if work > MAX_NODE_UPDATES:
        raise InputError(f"{source}: {span:.4g} s of simulated time is about {span / dt:.3g} steps "
                         f"of {nodes} nodes ({work:.2g} node updates, the initial CFL step {dt:.3g} s); "
                         f"at most {MAX_NODE_UPDATES:.0e} (hours on one core: shorten t_end / cycles)")
