"""The ALE moving mesh: harmonic extension (mesh_motion) and the flow solver on the moved geometry.

References: closed forms (an affine map; the uniform flow u = U, p = P of the geometric conservation
law) and the rigid solver's own results (zero motion must not change a bit)."""

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import numpy as np  # noqa: E402

from venosus.errors import ComputationError  # noqa: E402
from venosus.threed import fluid, mesh_motion, pipe  # noqa: E402

CASE = pipe.PipeCase(h=0.8e-3, L=5e-3)  # 471 P2 tetrahedra
COMM = MPI.COMM_WORLD
FACES = {"in": pipe.TAG_IN, "out": pipe.TAG_OUT}


def _mesh():
    return pipe.pipe_mesh(COMM, CASE)


def _bulge(amplitude):
    """Radial wall displacement ``amplitude * R sin(pi x / L)`` (zero at the end faces), plus an
    axial shift and a y-z shear, so the interior motion is smooth but not affine."""
    L, R = CASE.L, CASE.R

    def d(x):
        s = amplitude * np.sin(np.pi * x[0] / L)
        return np.vstack([0.3 * R * s**2, s * x[1] * (1 + x[2] / R), s * x[2]])
    return d


def test_harmonic_extension_reproduces_an_affine_motion_exactly():
    data = _mesh()
    mesh = data.mesh
    mm = mesh_motion.MeshMotion(mesh, data.facet_tags, wall=[pipe.TAG_IN, pipe.TAG_OUT, pipe.TAG_WALL])
    interior = np.setdiff1d(np.arange(mm.V.dofmap.index_map.size_local), mm._wall_dofs)
    assert interior.size > 50  # interior P2 nodes whose motion the Laplace solve decides
    A = np.array([[1.1, 0.05, 0.0], [0.02, 0.95, 0.1], [0.0, -0.03, 1.05]])
    c = np.array([1e-4, -2e-4, 3e-5])
    x0 = mesh.geometry.x.copy()
    inc = mm.move(lambda x: (A - np.eye(3)) @ x + c[:, None], dt=1e-3)
    assert np.abs(mesh.geometry.x - (x0 @ A.T + c)).max() < 1e-15  # m; measured 9e-19 (|x| ~ 5e-3)
    # the P2 nodes (edge midpoints included) are the geometry: det J / det J_ref = det A in every cell
    assert mm.last_quality == pytest.approx(np.linalg.det(A), rel=1e-12)
    assert np.abs(inc.x.array.reshape(-1, 3) - (mm._X_ref @ (A - np.eye(3)).T + c)).max() < 1e-15
    mm.destroy()


@pytest.mark.parametrize("scheme", ["be", "bdf2"])
def test_geometric_conservation_uniform_flow_stays_uniform(scheme):
    """GCL: u = U (constant, with components across the tube), p = P is an exact solution of the
    ALE equations on any moving mesh (Dirichlet u = U on the wall, P = 5 Pa on both end faces); the
    mesh bulges and shears (wall displacement up to 0.15 R, grid velocity up to 0.17 m/s, 1.7 |U|),
    so the convecting velocity U - u_g is far from uniform. After 6 steps the discrete solution must
    still be U and P to round-off: measured 7e-15 relative (velocity), 1e-13 relative (pressure)."""
    data = _mesh()
    ns = fluid.NavierStokes(data.mesh, data.facet_tags, FACES, pipe.TAG_WALL,
                            fluid.FluidParams(rho=CASE.rho, mu=CASE.mu, dt=1e-3, scheme=scheme))
    mm = mesh_motion.MeshMotion(data.mesh, data.facet_tags, wall=pipe.TAG_WALL,
                                fixed=[pipe.TAG_IN, pipe.TAG_OUT], fluid=ns, wall_velocity=False)
    U, P = np.array([0.1, 0.02, -0.01]), 5.0
    uniform = lambda x: np.tile(U[:, None], (1, x.shape[1]))  # noqa: E731
    ns.u_wall.interpolate(uniform)
    ns.lifting = True
    ns.u_n.interpolate(uniform)
    grid_speed = 0.0
    for n in range(6):
        mm.move(_bulge(0.15 * np.sin(2 * np.pi * (ns.t + 1e-3) / 0.01)))
        grid_speed = max(grid_speed, np.abs(ns.u_g.x.array).max())
        ns.step(lambda Q, P3: {"in": (P, 0.0), "out": (P, 0.0)})
        assert np.abs(ns.u_n.x.array.reshape(-1, 3) - U).max() < 1e-11 * np.linalg.norm(U)
        assert np.abs(ns.p_k.x.array - P).max() < 1e-9 * P
    assert grid_speed > np.linalg.norm(U)  # the mesh really moved, faster than the flow
    assert mm.last_quality < 0.8


def test_split_matrix_follows_the_moved_mesh():
    """After a move, the constant parts re-assembled by ``mesh_moved``: the split matrix equals the
    full form assembled on the moved geometry, to round-off against the change the move made."""
    from dolfinx.fem import petsc

    data = _mesh()
    ns = fluid.NavierStokes(data.mesh, data.facet_tags, FACES, pipe.TAG_WALL,
                            fluid.FluidParams(rho=CASE.rho, mu=CASE.mu), outlets=("out",))
    ns.u_k.interpolate(lambda x: np.vstack([0.1 + 20 * x[1], 5 * x[2], 0 * x[0] - 3 * x[1]]))
    A_rigid = ns._matrix.assemble(1.0 / ns.params.dt).copy()
    mm = mesh_motion.MeshMotion(data.mesh, data.facet_tags, wall=pipe.TAG_WALL,
                                fixed=[pipe.TAG_IN, pipe.TAG_OUT], fluid=ns)
    mm.move(_bulge(0.1))
    A_split = ns._matrix.assemble(1.0 / ns.params.dt).copy()
    A_full = petsc.create_matrix(ns.a)
    petsc.assemble_matrix(A_full, ns.a, bcs=ns.bcs)
    A_full.assemble()
    A_rigid.axpy(-1.0, A_full)
    A_split.axpy(-1.0, A_full)
    # (the norm of A is its Dirichlet rows' unit diagonal: compare with the change the move made)
    print(f"|A_split - A_full| {A_split.norm():.3e}, |A_rigid - A_full| {A_rigid.norm():.3e}")
    assert A_split.norm() < 1e-9 * A_rigid.norm()


def test_quality_check_stops_a_tangling_motion():
    data = _mesh()
    mesh = data.mesh
    mm = mesh_motion.MeshMotion(mesh, data.facet_tags, wall=pipe.TAG_WALL, fixed=[pipe.TAG_IN, pipe.TAG_OUT],
                                min_quality=0.1)
    with pytest.raises(mesh_motion.MeshQualityError) as err:
        for k in range(1, 20):  # the wall pinched inwards by 0.1 R more each step
            x_before = mesh.geometry.x.copy()
            mm.move(_bulge(-0.1 * k), dt=1e-3)
    message = str(err.value)
    assert isinstance(err.value, ComputationError)
    assert "\n" not in message and message.startswith(f"mesh motion step {k}: worst cell quality")
    assert 3 < k < 12 and mm.steps == k - 1
    assert np.array_equal(mesh.geometry.x, x_before)  # the refused move left the mesh as it was


def _run(moving: bool, steps: int = 3):
    data = _mesh()
    ns = fluid.NavierStokes(data.mesh, data.facet_tags, FACES, pipe.TAG_WALL,
                            fluid.FluidParams(rho=CASE.rho, mu=CASE.mu, dt=2e-3, scheme="bdf2"),
                            outlets=("out",), no_tangential=("in", "out"))
    mm = mesh_motion.MeshMotion(data.mesh, data.facet_tags, wall=pipe.TAG_WALL,
                                fixed=[pipe.TAG_IN, pipe.TAG_OUT], fluid=ns) if moving else None
    for n in range(steps):
        if mm is not None:
            mm.move(lambda x: 0.0 * x)
        ns.step(lambda Q, P3: {"in": (20.0, 0.0), "out": (0.0, 2e8)})
    return ns


def test_zero_motion_is_bit_identical_to_the_rigid_solver():
    """Serial: bit for bit. On several ranks two rigid runs already differ in the last bits (parallel
    MUMPS and reductions: measured 1.5e-16 m/s on 2 ranks), so there the check is to 1e-13 relative."""
    rigid, moving = _run(False), _run(True)
    assert moving.lifting and not rigid.lifting
    assert np.abs(rigid.u_n.x.array).max() > 1e-3  # a real flow (m/s)
    if COMM.size == 1:
        assert np.array_equal(rigid.u_n.x.array, moving.u_n.x.array)
        assert np.array_equal(rigid.p_k.x.array, moving.p_k.x.array)
        assert rigid.face_pressure == moving.face_pressure
    else:
        for a, b in ((rigid.u_n, moving.u_n), (rigid.p_k, moving.p_k)):
            assert np.allclose(a.x.array, b.x.array, rtol=0, atol=1e-13 * np.abs(a.x.array).max())
        assert rigid.face_pressure == pytest.approx(moving.face_pressure, rel=1e-13)


def test_sliding_end_faces_follow_a_radial_expansion_exactly():
    """A uniform radial wall expansion d = eps (y, z components about the axis) with sliding end faces:
    the faces take eps * r e_r in their plane, so the whole motion is the linear map diag(1, 1+eps,
    1+eps) about the axis, which the harmonic extension reproduces to round-off (closed form)."""
    data = _mesh()
    mesh = data.mesh
    mm = mesh_motion.MeshMotion(mesh, data.facet_tags, wall=[pipe.TAG_WALL], sliding=[pipe.TAG_IN, pipe.TAG_OUT])
    eps = 0.03
    x0 = mesh.geometry.x.copy()
    mm.move(lambda x: np.vstack([0.0 * x[0], eps * x[1], eps * x[2]]), dt=1e-3)
    expected = x0 * np.array([1.0, 1.0 + eps, 1.0 + eps])
    assert np.abs(mesh.geometry.x - expected).max() < 1e-12 * CASE.R
    # the end faces stayed in their planes x = 0 and x = L
    X = mm._X_ref
    for face in mm._sliding:
        d = mm.d.x.array.reshape(-1, 3)[face.dofs]
        assert np.abs(d[:, 0]).max() < 1e-15
        assert np.abs(face.normal[0]) == pytest.approx(1.0, abs=1e-12)
    mm.destroy()


def test_sliding_end_faces_follow_an_axial_stretch():
    """A wall stretched uniformly along the axis, d = (eps x, 0, 0): the end faces translate with their
    rims (x = 0 stays, x = L moves by eps L), the whole motion is x -> (1 + eps) x."""
    data = _mesh()
    mesh = data.mesh
    mm = mesh_motion.MeshMotion(mesh, data.facet_tags, wall=[pipe.TAG_WALL], sliding=[pipe.TAG_IN, pipe.TAG_OUT])
    eps = 0.05
    x0 = mesh.geometry.x.copy()
    mm.move(lambda x: np.vstack([eps * x[0], 0.0 * x[1], 0.0 * x[2]]), dt=1e-3)
    assert np.abs(mesh.geometry.x - x0 * np.array([1.0 + eps, 1.0, 1.0])).max() < 1e-12 * CASE.L
    mm.destroy()


def test_a_sliding_face_that_is_not_plane_is_refused():
    data = _mesh()
    with pytest.raises(Exception, match="not planar"):
        mesh_motion.MeshMotion(data.mesh, data.facet_tags, wall=[pipe.TAG_IN], sliding=[pipe.TAG_WALL])


def test_place_starts_at_rest_and_reference_restores_the_geometry():
    """``place`` moves the mesh to a stretched start with zero grid velocity; the next move to the same
    wall displacement has zero grid velocity, one to a further stretch ``(eps2 - eps1) x / dt`` (closed
    form); inside ``reference()`` the mesh is back at its reference coordinates, after it where it was."""
    data = _mesh()
    mesh = data.mesh
    mm = mesh_motion.MeshMotion(mesh, data.facet_tags, wall=[pipe.TAG_WALL], sliding=[pipe.TAG_IN, pipe.TAG_OUT])
    x0 = mesh.geometry.x.copy()
    stretch = lambda eps: (lambda x: np.vstack([eps * x[0], 0.0 * x[1], 0.0 * x[2]]))
    mm.place(stretch(0.02))
    assert np.abs(mesh.geometry.x - x0 * np.array([1.02, 1.0, 1.0])).max() < 1e-12 * CASE.L
    assert not np.any(mm.u_g.x.array)
    mm.move(stretch(0.02), dt=1e-3)
    assert np.abs(mm.u_g.x.array).max() < 1e-12 * CASE.L / 1e-3
    mm.move(stretch(0.03), dt=1e-3)
    expected = (0.01 * mm._X_ref[:, 0]) / 1e-3
    assert np.abs(mm.u_g.x.array.reshape(-1, 3)[:, 0] - expected).max() < 1e-9 * CASE.L / 1e-3
    moved = mesh.geometry.x.copy()
    with mm.reference():
        assert np.array_equal(mesh.geometry.x, x0)
    assert np.array_equal(mesh.geometry.x, moved)
    mm.destroy()
