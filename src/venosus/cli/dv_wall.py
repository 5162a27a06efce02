"""``venosus dv wall-static``: the static analysis of the wall solid (:mod:`venosus.threed.wall_static`)."""

from __future__ import annotations

from venosus.cli.dv_common import geometry, grid_level
from venosus.errors import InputError
from venosus.io.outputs import output_dir


def _pressure_list(text: str, flag: str) -> list[float]:
    """``A:B:STEP`` (inclusive) or ``P1,P2,...`` in mmHg."""
    try:
        if ":" in text:
            a, b, step = (float(x) for x in text.split(":"))
            if not step > 0 or b < a:
                raise ValueError
            n = int(round((b - a) / step))
            return [a + k * step for k in range(n + 1)]
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise InputError(f"{flag} {text!r}: expected START:STOP:STEP or P1,P2,... in mmHg") from None


def wall_static(args) -> int:
    from mpi4py import MPI

    from venosus.threed import wall_static

    geom = geometry(args)
    grid_level(args)
    p = wall_static.check_pressures(
        _pressure_list(args.pressures_mmhg, "--pressures-mmhg") if args.pressures_mmhg
        else wall_static.PRESSURES_MMHG, "--pressures-mmhg")
    out = output_dir(args.out, files=("summary.json", "zc.png", "wave_speed_IUV.csv"))
    comm = MPI.COMM_WORLD
    res = wall_static.run(comm, geom, args.grid, p, out, log=lambda m: print(m, flush=True))
    if comm.rank == 0:
        for f, d in res["faces"].items():
            print(f"Gamma_{f}: A {d['A_mm2'][0]:.3f} -> {d['A_mm2'][-1]:.3f} mm^2, c {min(d['c_m_s']):.2f}-"
                  f"{max(d['c_m_s']):.2f} m/s over 0-{p[-1]:g} mmHg")
        print(f"{res['newton']['load_steps']} load steps, {res['newton']['iterations_total']} Newton iterations, "
              f"{res['seconds']:.0f} s; tables in {out}/wave_speed_*.csv (use with dv cfd --wave-speed-table {out})")
    return 0
