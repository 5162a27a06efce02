"""What the diagnosis scripts share: the folder of the saved states, a timed log, and the wall of
dv unload's iteration 2 (case 2, grid 1, --dv-cells 3; D0 4.123 / 2.394 / 0.696 / 1.789 mm, the notch
scaled with the isthmus) on MPI.COMM_WORLD."""
import os
import time

from mpi4py import MPI

DIR = os.environ.get("UNLOAD_WALL_DIR", "out/unload_wall")  # the saved states (trace.py writes them)
D0 = dict(D_IUV=4.123, D_LPV=2.394, D_DVin=0.696, D_DVout=1.789)
_T0 = time.perf_counter()


def log(message: str) -> None:
    print(f"[{time.perf_counter() - _T0:7.1f}] {message}", flush=True)


def wall_of_iteration_2(config=None):
    """(comm, geom, wall): the stretched-to-be static wall (nothing applied yet)."""
    import venosus.threed  # noqa: F401
    from venosus.threed import mesh as mesh_mod
    from venosus.threed.geometry import Bifurcation
    from venosus.threed.wall_static import bifurcation_wall

    comm = MPI.COMM_WORLD
    base = Bifurcation.from_case(2)
    notch = float(base.notch_radius) * D0["D_DVin"] / float(base.D_DVin)
    geom, _ = mesh_mod.calibrated(comm, base.replace(**D0, notch_radius=notch))
    kw = {} if config is None else {"config": config}
    wall, _ = bifurcation_wall(comm, geom, mesh_mod.dv_resolved(1, 3.0), **kw)
    return comm, geom, wall
