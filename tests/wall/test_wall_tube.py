"""Incompressible tube: closed-form Neo-Hooke, inverse solve, stress profiles, penalty FE limit."""

import numpy as np
import pytest
from scipy.integrate import quad

from venosus.errors import ConvergenceError, InputError
from venosus.wall.materials import FiberDispersion, IsoExp, NeoHooke
from venosus.wall.tube import TubeGeometry, inflate, stress_profile, tube_state
from venosus.wall.tube_fe import mesh, solve_fe

G = TubeGeometry(2.0e-3, 2.6e-3)


def neo_hooke_closed_form(mu, g, lz, ri):
    """p and F_z of the incompressible Neo-Hookean tube, integrated by hand (see docs/wall.md)."""
    ro = np.sqrt((g.Ro ** 2 - g.Ri ** 2) / lz + ri ** 2)
    li, lo = ri / g.Ri, ro / g.Ro
    p = mu / lz * (np.log(li / lo) + (1 / lo ** 2 - 1 / li ** 2) / (2 * lz))
    a = g.Ri ** 2 - lz * ri ** 2
    Fz = np.pi * mu * ((ro ** 2 - ri ** 2) * (lz ** 2 - 1 / lz) + a / lz ** 2 * (np.log(g.Ro / g.Ri) - np.log(ro / ri)))
    return p, Fz


@pytest.mark.parametrize("lz", [0.9, 1.0, 1.25])
def test_neo_hooke_tube_closed_form(lz):
    ri = np.array([1.6e-3, 1.9e-3, 2.2e-3, 3.0e-3]) / np.sqrt(lz)
    st = tube_state(NeoHooke(c1=1000.0), G, lz, ri)
    p, Fz = neo_hooke_closed_form(2000.0, G, lz, ri)
    assert np.allclose(st.p, p, rtol=1e-8, atol=0)
    assert np.allclose(st.Fz, Fz, rtol=1e-8, atol=1e-8 * np.max(np.abs(Fz)))


def test_axial_force_by_parts_matches_direct_integration():
    """Eq. 7.14 evaluated literally: 2 pi int sigma_zz r dr - p pi ri^2 with sigma_rr from Eq. 6.2."""
    m = IsoExp(a1=1320.5, a2=702.1, a3=5.55)
    lz, ri = 1.15, 2.1e-3
    prof = stress_profile(m, G, lz, ri, n=801)
    direct = 2 * np.pi * np.trapezoid(prof.sigma_zz * prof.r, prof.r) - prof.p * np.pi * ri ** 2
    assert direct == pytest.approx(tube_state(m, G, lz, ri).Fz, rel=1e-5)
    assert prof.sigma_rr[0] == pytest.approx(-prof.p, rel=1e-10)
    assert prof.sigma_rr[-1] == 0.0
    # pressure by quad of Eq. 7.13 with an independent integrator
    def integrand(r):
        R = np.sqrt(G.Ri ** 2 + lz * (r * r - ri * ri))
        c = np.array([(R / (r * lz)) ** 2, (r / R) ** 2, lz ** 2])
        s = m.cauchy_principal(c)
        return (s[1] - s[0]) / r
    p_quad = quad(integrand, ri, prof.r[-1], epsabs=0, epsrel=1e-12)[0]
    assert tube_state(m, G, lz, ri).p == pytest.approx(p_quad, rel=1e-10)


def test_inverse_solve_round_trip_and_report():
    m = FiberDispersion(c1=420.0, k1=2435.0, k2=6.8, alpha=np.radians(4.3))
    g = TubeGeometry.from_wall_area(1.48e-3, 37e-6)
    p = np.linspace(0, 1500, 7)
    sol = inflate(m, g, 1.18, p)
    assert sol.converged and sol.iterations < 20 and sol.residual < 1e-8
    assert np.allclose(tube_state(m, g, 1.18, sol.ri).p, p, atol=1e-8)
    assert np.all(np.diff(sol.ri) > 0)
    warm = inflate(m, g, 1.18, p, guess=sol.ri * 1.01)
    assert np.allclose(warm.ri, sol.ri, rtol=1e-11)


def test_neo_hooke_limit_point_raises():
    with pytest.raises(ConvergenceError, match="beyond the model's maximum"):
        inflate(NeoHooke(c1=1000.0), G, 1.0, [2000.0])


def test_geometry_validation():
    with pytest.raises(InputError, match="Ro"):
        TubeGeometry(2e-3, 1e-3)
    assert TubeGeometry.from_ratio(2.14e-3, 7.0).H == pytest.approx(2.14e-3 / 7.0)
    assert TubeGeometry.from_wall_area(1e-3, 5e-6).wall_area == pytest.approx(5e-6)


def test_penalty_fe_converges_to_incompressible_limit():
    base = FiberDispersion(c1=420.0, k1=2435.0, k2=6.8, alpha=np.radians(4.3))
    g = TubeGeometry.from_wall_area(1.48e-3, 37e-6)
    ref = inflate(base, g, 1.18, [700.0])
    errs = []
    for k in (1e2, 1e3, 1e4, 1e5):
        m = FiberDispersion(c1=420.0, k1=2435.0, k2=6.8, alpha=np.radians(4.3), kappa=k * 420.0)
        fe = solve_fe(m, g, 1.18, 700.0, n_elements=10, bias=15.0)
        assert fe.converged and fe.iterations < 20
        errs.append((abs(fe.ri / ref.ri[0] - 1), abs(fe.Fz / ref.Fz[0] - 1), np.max(np.abs(fe.J - 1))))
    errs = np.array(errs)
    assert np.all(np.diff(errs, axis=0) < 0)  # every error falls as kappa grows
    assert np.all(errs[1:, 0] / errs[:-1, 0] < 0.2)  # about 1/kappa
    assert errs[-1, 0] < 1e-5 and errs[-1, 1] < 1e-4


def test_penalty_fe_neo_hooke_mesh_and_requirements():
    m = NeoHooke(c1=1000.0, kappa=1e9)
    ref = inflate(m.incompressible_limit(), G, 1.2, [200.0])
    fe = solve_fe(m, G, 1.2, 200.0, n_elements=20)
    assert fe.ri == pytest.approx(ref.ri[0], rel=1e-5)
    assert fe.Fz == pytest.approx(ref.Fz[0], rel=1e-5)
    nodes = mesh(G, 10, 15.0)
    h = np.diff(nodes[0::2])
    assert h[-1] / h[0] == pytest.approx(15.0) and nodes[0] == G.Ri and nodes[-1] == pytest.approx(G.Ro)
    with pytest.raises(InputError, match="kappa"):
        solve_fe(NeoHooke(c1=1000.0), G, 1.0, 100.0)
