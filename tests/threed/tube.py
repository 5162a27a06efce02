"""The Womersley tube the flow-solver tests share (venosus.threed.pipe, 0.7 mm cells) and a flow solver
on it with the tube's faces, walls and outlet; imported by the test modules after their
``importorskip`` of DOLFINx and gmsh."""

from mpi4py import MPI

from venosus.threed import fluid, pipe

CASE = pipe.PipeCase(h=0.7e-3)
COMM = MPI.COMM_WORLD


def mesh():
    return pipe.pipe_mesh(COMM, CASE)


def solver(tube, **params):
    """The flow solver (``fluid.flow_solver``) on ``tube`` (from :func:`mesh`) with the tube's fluid and
    ``FluidParams(**params)``."""
    return fluid.flow_solver(tube.mesh, tube.facet_tags, {"in": pipe.TAG_IN, "out": pipe.TAG_OUT}, pipe.TAG_WALL,
                              fluid.FluidParams(rho=CASE.rho, mu=CASE.mu, **params), outlets=("out",),
                              no_tangential=("in", "out"))
