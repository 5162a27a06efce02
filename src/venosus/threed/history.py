"""The per-step record of a bifurcation CFD run (:func:`venosus.threed.cfd.run`).

:class:`History` keeps one list per column, in clinical units where the name says so:
``t_s``, ``iterations`` (nonlinear), ``linear_iterations``, ``step_s`` (wall time of the step), then
per lumped-end face ``Q_<face>_ml_min`` (outward flow) and ``P_<face>_mmHg`` (face pressure), then
per section ``<section>_Q``, ``_A``, ``_Vmax``, ``_Vmean`` (SI, :meth:`SectionSampler.measure
<venosus.threed.post.SectionSampler.measure>`), then the caller's ``extra`` columns. :attr:`History.columns` is the mapping that
:mod:`venosus.threed.report` reduces and writes as ``history.csv`` (in this column order).
:meth:`History.record_profiles` keeps the u.n samples of chosen sections for the profile figure.

No DOLFINx here: ``ns`` is any object with ``t``, ``linear_iterations``, ``flow(face)``,
``face_pressure`` and ``u_n`` (:class:`venosus.threed.fluid.NavierStokes`).
"""

from __future__ import annotations

from venosus.units import ML_PER_MIN, MMHG

#: m^3/s -> ml/min (= 6e7 exactly in floating point)
ML_MIN_PER_M3_S = 1.0 / ML_PER_MIN
#: the section quantities recorded every step (keys of SectionSampler.measure; its "h" is left out,
#: the report forms h from the cycle means, Eq. 8.5)
SECTION_QUANTITIES = ("Q", "A", "Vmax", "Vmean")


class History:
    """Columns of per-step values for the lumped-end ``faces`` and the ``sections`` (names)."""

    def __init__(self, faces, sections, profile_sections=(), extra=()):
        self.faces = tuple(faces)
        self.sections = tuple(sections)
        self.extra = tuple(extra)
        self.columns: dict[str, list] = {"t_s": [], "iterations": [], "linear_iterations": [], "step_s": []}
        for k in self.faces:
            self.columns[f"Q_{k}_ml_min"], self.columns[f"P_{k}_mmHg"] = [], []
        for name in self.sections:
            for q in SECTION_QUANTITIES:
                self.columns[f"{name}_{q}"] = []
        for name in self.extra:  # a caller's own columns (e.g. the FSI's coupling iterations), last
            self.columns[name] = []
        #: u.n over each of ``profile_sections``, one array per recorded step
        self.profiles: dict[str, list] = {name: [] for name in profile_sections}

    def __getitem__(self, key: str) -> list:
        return self.columns[key]

    def record(self, ns, samplers, iterations: int, step_s: float, extra: dict | None = None,
               flows: dict | None = None) -> None:
        """Append the state after a step: time, iteration counts, face flows and pressures, sections,
        and the ``extra`` columns (a value for each name given at construction). ``flows``: the face
        flows (m^3/s) measured by the caller (on a moving mesh: on the current mesh, while the sections
        are sampled on the reference one); default ``ns.flow``."""
        h = self.columns
        h["t_s"].append(ns.t), h["iterations"].append(iterations), h["step_s"].append(step_s)
        h["linear_iterations"].append(ns.linear_iterations)
        for k in self.faces:
            h[f"Q_{k}_ml_min"].append((ns.flow(k) if flows is None else flows[k]) * ML_MIN_PER_M3_S)
            h[f"P_{k}_mmHg"].append(ns.face_pressure[k] / MMHG)
        for name in self.sections:
            m = samplers[name].measure(ns.u_n)
            for q in SECTION_QUANTITIES:
                h[f"{name}_{q}"].append(m[q])
        for name in self.extra:
            h[name].append((extra or {})[name])

    def record_profiles(self, ns, samplers) -> None:
        """Append u.n over each profile section (collective: every rank calls it)."""
        for name, rows in self.profiles.items():
            rows.append(samplers[name].normal_velocity(ns.u_n))

    def last(self, key: str) -> float:
        return self.columns[key][-1]

    def progress(self, n: int, n_total: int, ns) -> str:
        """The progress line after step ``n`` (0-based) of ``n_total``."""
        last = self.last
        return (f"step {n + 1}/{n_total} t = {ns.t:.3f} s: {last('iterations')} it, {ns.linear_iterations} lin. "
                f"it, {last('step_s'):.2f} s; Q_IUV {-last('Q_IUV_ml_min'):.1f} Q_DV {last('Q_DV_ml_min'):.1f} "
                f"Q_LPV {last('Q_LPV_ml_min'):.1f} ml/min; P_IUV {last('P_IUV_mmHg'):.2f} mmHg")
