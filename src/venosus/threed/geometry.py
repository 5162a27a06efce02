"""Parametric geometry of the IUV / DV / LPV bifurcation (thesis Fig. 8.2, Tables 8.1 and 8.4).

The figure itself is lost (only its caption survives), so the construction below is a documented
choice that honours every number the text gives:

* the intra-abdominal umbilical vein (IUV) is a straight tube of length ``L_IUV`` and diameter
  ``D_IUV`` along +x, ending at the origin O;
* it then bends with mean curvature radius ``R0`` through the tract angle ``beta0`` (towards +y),
  the diameter changing smoothly (cosine ramp) from ``D_IUV`` to ``D_LPV``;
* the left portal vein (LPV) continues straight for ``L_LPV``;
* the ductus venosus (DV) leaves from O along the unit vector
  ``d = (cos a cos b, -sin a cos b, sin b)`` with ``a = alpha0_DV`` (in the bifurcation plane, away
  from the LPV) and ``b = alpha0_IUV`` (out of that plane). For ``a = b = 0`` the DV continues the
  IUV axis, the LPV curving away from it. The DV is a tube of the isthmus diameter ``D_isthmus``
  from O to ``s_in``, the first axial position where its whole circle lies outside the IUV lumen,
  and a diverging cone from ``D_isthmus`` at ``s_in`` to ``D_DVout`` at ``s_in + L_DV`` (its
  outlet, Gamma_DV). The isthmus junction is rounded with the notch (fillet) radius
  ``notch_radius`` (NOTES.md item 8: not given by the thesis; 0 means a sharp edge).
* ``D_DVin`` is, as in the thesis (Fig. 8.2 note, Sec. 8.2.2), the mean diameter of the three
  cross-sections over the 2 mm sample volume from ``s_in``; the cone widens and the notch fillet
  widens the first section, so the tube is built narrower: ``D_isthmus`` (``None``: equal to
  ``D_DVin``, uncalibrated) is found by :func:`venosus.threed.cad.calibrate_isthmus`, which
  measures the sections' areas on the solid model (equivalent diameter ``sqrt(4 A / pi)``).

Lengths are in millimetres in this module (gmsh works best at unit scale); the meshes are scaled to
SI metres when they are read into DOLFINx.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from venosus.errors import InputError
from venosus.thesis import INPUTS, case_inputs, table_8_4_row

_CASE2 = table_8_4_row(2).inputs


#: the range of each parameter (mm, deg) within which the construction is meaningful for a fetal vein:
#: a choice, about 1/5 to 5 times the Table 8.1/8.4 values (lengths, diameters), angles short of folding
RANGES = {
    "D_IUV": (1.0, 20.0), "D_LPV": (0.5, 15.0), "D_DVin": (0.3, 8.0), "D_DVout": (0.3, 10.0),
    "L_IUV": (2.0, 150.0), "L_LPV": (1.0, 50.0), "L_DV": (2.0, 60.0), "R0": (1.0, 100.0),
    "beta0": (1.0, 179.0), "alpha0_DV": (-80.0, 80.0), "alpha0_IUV": (-80.0, 80.0),
    "notch_radius": (0.0, 5.0), "sample_volume": (0.2, 10.0), "D_isthmus": (0.2, 8.0),
}


def parameter_problem(name: str, value: float) -> str | None:
    """Why ``value`` is not a valid geometry parameter ``name`` (None: it is)."""
    lo, hi = RANGES[name]
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        return f"expected a finite number in [{lo:g}, {hi:g}]"
    if not lo <= value <= hi:
        return f"out of range (expected {lo:g} ... {hi:g}; {'mm' if name[0] in 'DLRns' else 'deg'})"
    return None


#: the notch fillet radius (mm) of the isthmus junction: the thesis gives none (NOTES.md item 8). Its
#: Sec. 8.4 attributes an IUV-ward skew of the isthmus jet to a sharp notch, while its jet leans towards
#: the LPV in every case (Sec. 8.3.3, Fig. 8.9). Measured on case 2, grid 1, calibrated ends (the
#: ``skew_toward_LPV`` of ``dv cfd``): notch 0.3 mm -0.065 (towards the IUV), 1.0 mm +0.13, 2.0 mm +0.30
#: (towards the LPV on all three sample-volume sections). But OCC cannot fillet the angled junctions of
#: cases 4 and 5 above 0.5 mm (case 9 fails at 2.0 mm), so the default stays 0.3 mm, which builds every
#: Table 8.4 case; ``--set notch_radius=2.0`` gives the thesis' jet direction where it builds
#: (docs/threed.md, "The isthmus")
NOTCH_RADIUS_MM = 0.3


@dataclass(frozen=True)
class Bifurcation:
    """Geometry parameters, lengths in mm and angles in degrees (names as in the thesis)."""

    D_IUV: float = _CASE2["D_IUV_mm"]
    D_LPV: float = _CASE2["D_LPV_mm"]
    D_DVin: float = _CASE2["D_DVin_mm"]
    D_DVout: float = _CASE2["D_DVout_mm"]
    L_IUV: float = INPUTS.L0_IUV_mm
    L_LPV: float = INPUTS.L0_LPV_mm
    L_DV: float = INPUTS.L0_DV_mm
    R0: float = INPUTS.R0_IUV_mm
    beta0: float = INPUTS.beta0_IUV_deg
    alpha0_DV: float = _CASE2["alpha0_DV_deg"]
    alpha0_IUV: float = _CASE2["alpha0_IUV_deg"]
    notch_radius: float = NOTCH_RADIUS_MM  # a choice (NOTES.md item 8: not given by the thesis; see below)
    sample_volume: float = INPUTS.sample_volume_mm
    D_isthmus: float | None = None  # built isthmus diameter; None: D_DVin (see calibrate_isthmus)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is not None:
                reason = parameter_problem(f.name, value)
                if reason:
                    raise InputError(f"geometry parameter {f.name} = {value!r}: {reason}")
        if self.R0 <= max(self.D_IUV, self.D_LPV) / 2:
            raise InputError(f"geometry parameter R0 = {self.R0:g} mm must exceed the vessel radius "
                             f"{max(self.D_IUV, self.D_LPV) / 2:g} mm (the bend would fold onto itself)")
        if self.D_isthmus is not None and not self.D_isthmus < self.D_IUV:
            raise InputError(f"geometry parameter D_isthmus = {self.D_isthmus:g} mm: expected below D_IUV = "
                             f"{self.D_IUV:g} mm")
        if self.sample_volume >= self.L_DV:
            raise InputError(f"geometry parameter sample_volume = {self.sample_volume:g} mm: expected shorter "
                             f"than the DV, L_DV = {self.L_DV:g} mm")

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def from_case(cls, case: int, **overrides) -> "Bifurcation":
        """The geometry of Table 8.4 ``case``; any parameter can be overridden by name."""
        row = case_inputs(case)
        kw = dict(D_IUV=row["D_IUV_mm"], D_LPV=row["D_LPV_mm"], D_DVin=row["D_DVin_mm"],
                  D_DVout=row["D_DVout_mm"], alpha0_DV=row["alpha0_DV_deg"],
                  alpha0_IUV=row["alpha0_IUV_deg"])
        kw.update(overrides)
        return cls.with_values(**kw)

    @classmethod
    def with_values(cls, **kw) -> "Bifurcation":
        names = {f.name for f in dataclasses.fields(cls)}
        bad = sorted(set(kw) - names)
        if bad:
            raise InputError(f"unknown geometry parameter(s) {bad}; known: {sorted(names)}")
        return cls(**{k: (None if v is None else float(v)) for k, v in kw.items()})

    def replace(self, **kw) -> "Bifurcation":
        return self.with_values(**{**dataclasses.asdict(self), **kw})

    # -- centreline of the IUV-bend-LPV vessel ------------------------------------------------
    @property
    def beta(self) -> float:
        return math.radians(self.beta0)

    def bend_point(self, theta: float) -> np.ndarray:
        return np.array([self.R0 * math.sin(theta), self.R0 * (1 - math.cos(theta)), 0.0])

    def bend_tangent(self, theta: float) -> np.ndarray:
        return np.array([math.cos(theta), math.sin(theta), 0.0])

    def bend_radius(self, theta: float) -> float:
        s = 0.5 * (1 - math.cos(math.pi * theta / self.beta))
        return 0.5 * (self.D_IUV + (self.D_LPV - self.D_IUV) * s)

    def centreline(self, n: int = 400) -> tuple[np.ndarray, np.ndarray]:
        """Sampled centreline points (n, 3) and local lumen radii (n,) of the IUV-bend-LPV vessel."""
        pts, rad = [], []
        for x in np.linspace(-self.L_IUV, 0, n // 4, endpoint=False):
            pts.append([x, 0, 0]), rad.append(self.D_IUV / 2)
        for th in np.linspace(0, self.beta, n // 2, endpoint=False):
            pts.append(self.bend_point(th)), rad.append(self.bend_radius(th))
        c, t = self.bend_point(self.beta), self.bend_tangent(self.beta)
        for s in np.linspace(0, self.L_LPV, n // 4):
            pts.append(c + s * t), rad.append(self.D_LPV / 2)
        return np.asarray(pts, float), np.asarray(rad, float)

    def inside_main(self, x: np.ndarray) -> np.ndarray:
        """True where points ``x`` (m, 3) lie inside the IUV-bend-LPV lumen."""
        pts, rad = self.centreline(1200)
        d = np.linalg.norm(np.asarray(x)[:, None, :] - pts[None, :, :], axis=2)
        return np.any(d < rad[None, :], axis=1)

    # -- ductus venosus -----------------------------------------------------------------------
    @property
    def isthmus_diameter(self) -> float:
        """Diameter of the built isthmus tube (mm): ``D_isthmus``, or ``D_DVin`` if uncalibrated."""
        return self.D_DVin if self.D_isthmus is None else self.D_isthmus

    @property
    def dv_direction(self) -> np.ndarray:
        a, b = math.radians(self.alpha0_DV), math.radians(self.alpha0_IUV)
        return np.array([math.cos(a) * math.cos(b), -math.sin(a) * math.cos(b), math.sin(b)])

    def _dv_frame(self) -> tuple[np.ndarray, np.ndarray]:
        d = self.dv_direction
        e1 = np.cross(d, [0.0, 0.0, 1.0])
        if np.linalg.norm(e1) < 1e-8:
            e1 = np.array([1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        return e1, np.cross(d, e1)

    @functools.cached_property
    def s_in(self) -> float:
        """Axial DV position (mm from O) where the isthmus circle first lies wholly outside the IUV."""
        d = self.dv_direction
        e1, e2 = self._dv_frame()
        phi = np.linspace(0, 2 * np.pi, 48, endpoint=False)
        ring = 0.5 * self.isthmus_diameter * (np.outer(np.cos(phi), e1) + np.outer(np.sin(phi), e2))
        for s in np.arange(0.0, 4 * self.D_IUV + self.R0, 0.2):
            if not self.inside_main(s * d + ring).any():
                for s_fine in np.arange(max(s - 0.2, 0.0), s + 1e-9, 0.01):
                    if not self.inside_main(s_fine * d + ring).any():
                        return round(float(s_fine), 2)
        raise InputError("the DV axis never leaves the IUV lumen; check alpha0_DV/alpha0_IUV")

    # -- named places -------------------------------------------------------------------------
    def faces(self) -> dict[str, tuple[np.ndarray, np.ndarray, float]]:
        """End faces: name -> (centre, outward unit normal, radius), lengths in mm."""
        c, t = self.bend_point(self.beta), self.bend_tangent(self.beta)
        d = self.dv_direction
        return {
            "IUV": (np.array([-self.L_IUV, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0]), self.D_IUV / 2),
            "DV": ((self.s_in + self.L_DV) * d, d, self.D_DVout / 2),
            "LPV": (c + self.L_LPV * t, t, self.D_LPV / 2),
        }

    def sections(self) -> dict[str, tuple[np.ndarray, np.ndarray, float]]:
        """Cross-sections normal to the vessel axis: name -> (centre, unit normal along the flow,
        radius that bounds the section disc), lengths in mm. ``DVin_0..2`` span the 2 mm sample
        volume from the isthmus; ``DVout`` lies one DV-outlet radius upstream of Gamma_DV;
        ``IUV`` 8 mm upstream of the bend; ``LPV`` half way along the straight LPV."""
        d = self.dv_direction
        c, t = self.bend_point(self.beta), self.bend_tangent(self.beta)
        s0 = self.s_in
        out = {}
        for k in range(3):
            s = s0 + k * self.sample_volume / 2
            out[f"DVin_{k}"] = (s * d, d, 1.5 * self.dv_radius(s))
        s = s0 + self.L_DV - self.D_DVout / 2
        out["DVout"] = (s * d, d, 1.5 * self.dv_radius(s))
        out["IUV"] = (np.array([-8.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), 0.75 * self.D_IUV)
        out["LPV"] = (c + 0.5 * self.L_LPV * t, t, 0.75 * self.D_LPV)
        return out

    def dv_radius(self, s: float) -> float:
        """DV lumen radius at axial position s (mm from O)."""
        f = min(max((s - self.s_in) / self.L_DV, 0.0), 1.0)
        return 0.5 * (self.isthmus_diameter + (self.D_DVout - self.isthmus_diameter) * f)

    def wall_thickness(self) -> dict[str, float]:
        """Initial wall thickness H = D / (D/H) (mm) from the ratios of Sec. 8.2.2."""
        return {"IUV": self.D_IUV / INPUTS.DH_IUV, "LPV": self.D_LPV / INPUTS.DH_LPV,
                "DV_isthmus": self.isthmus_diameter / INPUTS.DH_DVin, "DV_outlet": self.D_DVout / INPUTS.DH_DVout}
