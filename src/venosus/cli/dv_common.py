"""What every ``venosus dv`` command shares: defaults, the case/grid/--set checks."""

from __future__ import annotations

from venosus.errors import InputError


#: the defaults of every dv command: the reference case on the coarsest grid (a bare command is quick)
DEFAULT_CASE, DEFAULT_GRID = 2, 1
#: the most cardiac cycles one ``dv cfd`` run takes (a bound on the work: 86 steps of minutes each)
MAX_CYCLES = 50


def int_in(value: int, flag: str, lo: int, hi: int) -> int:
    if not lo <= value <= hi:
        raise InputError(f"{flag} {value}: expected an integer {lo} ... {hi}")
    return value


def grid_level(args) -> None:
    """``--grid``: a level of Table 8.5 (1-4), checked before any meshing."""
    from venosus.threed.mesh import LEVELS

    if args.grid not in LEVELS:
        raise InputError(f"--grid {args.grid}: expected a grid level {min(LEVELS)}-{max(LEVELS)} (Table 8.5)")


def geometry(args):
    from venosus.threed.geometry import Bifurcation

    return Bifurcation.from_case(args.case, **overrides(args))


def overrides(args) -> dict[str, float]:
    """``--set NAME=VALUE`` items, each checked against the parameter's range (the flag is named)."""
    from venosus.threed.geometry import RANGES, parameter_problem
    from venosus.io.schema import suggest

    overrides = {}
    for item in args.set or []:
        if "=" not in item:
            raise InputError(f"--set {item!r}: expected NAME=VALUE")
        k, v = (x.strip() for x in item.split("=", 1))
        if k not in RANGES:
            raise InputError(f"--set {k}: unknown geometry parameter{suggest(k, tuple(RANGES))}")
        try:
            value = float(v)
        except ValueError:
            raise InputError(f"--set {k}={v}: {v!r} is not a number") from None
        reason = parameter_problem(k, value)
        if reason:
            raise InputError(f"--set {k}={v}: {reason}")
        overrides[k] = value
    return overrides


def delta_l_flag(text: str) -> dict[str, float] | None:
    """``--delta-l-mm IUV,DV,LPV``: the wall's three end displacements (mm), checked against their
    range (:func:`venosus.threed.wall_static.delta_l`); ``""``: None (the thesis' or a file's)."""
    if not text:
        return None
    from venosus.threed.wall_static import FACES, delta_l

    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        values = []
    if len(values) != len(FACES):
        raise InputError(f"--delta-l-mm {text!r}: expected three lengths {','.join(FACES)} in mm")
    return delta_l(dict(zip(FACES, values)), "--delta-l-mm")
