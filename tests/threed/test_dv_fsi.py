"""The compliant bifurcation's measurements and run pieces (venosus.threed.dv_fsi, dv_fsi_run).

References: closed forms (the diameter of a cylinder of nodes under a uniform radial displacement; the
DPI of a sinusoidal diameter, Eq. 8.9) and hand-built histories. The coupled run of the bifurcation
itself is the slow test at the end (a restart: 4 steps = 2 + 2 steps)."""

import math

import numpy as np
import pytest

pytest.importorskip("mpi4py")
pytest.importorskip("dolfinx")

from venosus.errors import InputError  # noqa: E402
from venosus.threed.dv_fsi import MIN_DIAMETER_NODES, SectionDiameter  # noqa: E402
from venosus.threed.dv_fsi_run import dpi_columns  # noqa: E402


def _cylinder(R, n_theta=24, zs=(-0.2e-3, 0.0, 0.2e-3)):
    th = np.linspace(0, 2 * np.pi, n_theta, endpoint=False)
    return np.array([[R * math.cos(t), R * math.sin(t), z] for z in zs for t in th])


def test_the_diameter_of_a_cylinder_follows_a_uniform_radial_displacement():
    R, delta = 1.0e-3, 3.0e-5
    X = _cylinder(R)
    # a far ring (another vessel) that must not count: outside 1.5 R
    X = np.vstack([X, _cylinder(2.0 * R, zs=(0.0,))])
    s = SectionDiameter("DVin_0", X, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), R)
    assert s.reference == pytest.approx(2 * R, rel=1e-12)
    er = np.zeros_like(X)
    r = np.hypot(X[:, 0], X[:, 1])
    er[:, 0], er[:, 1] = X[:, 0] / r, X[:, 1] / r
    # a uniform axial shift changes nothing; the radial displacement adds 2 delta
    d = delta * er + np.array([0.0, 0.0, 1e-4])
    assert s.diameter(d) == pytest.approx(2 * (R + delta), rel=1e-12)


def test_a_section_without_enough_wall_nodes_is_a_one_line_error():
    R = 1.0e-3
    X = _cylinder(R, n_theta=MIN_DIAMETER_NODES - 1, zs=(0.0,))
    with pytest.raises(InputError, match="section DVout: 7 interface nodes"):
        SectionDiameter("DVout", X, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), R)


def test_dpi_of_a_sinusoidal_diameter_is_eq_8_9():
    T, a, D0 = 0.43, 0.04, 2.0
    t = np.linspace(0.0, 2 * T, 2 * 86 + 1)
    hist = {"t_s": list(t)}
    for k, amp in (("DVin_0", a), ("DVin_1", 2 * a), ("DVin_2", 3 * a), ("DVout", a)):
        hist[f"D_{k}_mm"] = list(D0 * (1 + amp * np.sin(2 * np.pi * t / T)))
    out = dpi_columns(hist, last_start=87)  # the last cycle: rows 86..172
    exact = lambda amp: (1 + amp) / (1 - amp) - 1  # max D / min D - 1
    assert out["DPI_DVout"] == pytest.approx(exact(a), rel=1e-4)
    assert out["DPI_DVin"] == pytest.approx(np.mean([exact(a), exact(2 * a), exact(3 * a)]), rel=1e-4)
