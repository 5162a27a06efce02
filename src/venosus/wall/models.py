"""Named wall models and their parameters, as the CLI and params.json files spell them.

``neo-hooke``: c1 (Pa); ``iso-exp``: a1, a2 (Pa), a3, or equivalently c1, k1 (Pa), k2 of Eq. 8.12;
``fiber``: c1, k1 (Pa), k2, alpha_deg, beta_deg (default 10), N (default 180), kappa (Pa, optional);
``hgo``: c1, k1, k2, alpha_deg, kappa. Every model accepts ``kappa`` (penalty, Eq. 7.22): given, the
tube is solved by the penalty FE, otherwise in the incompressible limit. Parameter mappings are read
strictly (:class:`venosus.io.schema.Section`): unknown keys are errors with a suggestion.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from venosus.errors import InputError
from venosus.io.schema import Section, suggest
from venosus.wall.materials import FiberDispersion, FiberFamilies, IsoExp, Material, NeoHooke, hgo

MODELS = ("neo-hooke", "iso-exp", "fiber", "hgo")
VALID = {"neo-hooke": ("c1", "kappa"), "iso-exp": ("a1", "a2", "a3", "c1", "k1", "k2", "kappa"),
         "fiber": ("c1", "k1", "k2", "alpha_deg", "beta_deg", "N", "kappa"),
         "hgo": ("c1", "k1", "k2", "alpha_deg", "kappa")}


def make_material(model: str, params: Mapping, source: str = "--param") -> Material:
    """Build the material of ``model`` from a parameter mapping (SI units, angles in degrees)."""
    if model not in MODELS:
        where = "--model" if source == "--param" else f"{source}: model"
        raise InputError(f"{where} {model}: unknown model (expected one of {', '.join(MODELS)})"
                         f"{suggest(model, MODELS)}")
    s = Section(dict(params), source, "" if source == "--param" else "params")
    for key in s.keys():
        if key not in VALID[model]:
            raise s.error(key, f"unknown parameter '{key}' of model {model} (expected "
                               f"{', '.join(VALID[model])}){suggest(key, VALID[model])}")
    kappa = s.positive("kappa", None, unit="Pa") if s.has("kappa") else None
    if model == "neo-hooke":
        m: Material = NeoHooke(c1=s.positive("c1", unit="Pa"), kappa=kappa)
    elif model == "iso-exp":
        if s.has("a1") or not s.has("c1"):
            m = IsoExp(a1=s.number("a1", lo=0.0, unit="Pa"), a2=s.number("a2", lo=0.0, unit="Pa"),
                       a3=s.number("a3", lo=0.0), kappa=kappa)
        else:
            m = IsoExp.from_ck(s.number("c1", lo=0.0, unit="Pa"), s.number("k1", lo=0.0, unit="Pa"),
                               s.positive("k2"), kappa=kappa)
    elif model == "fiber":
        m = FiberDispersion(c1=s.number("c1", lo=0.0, unit="Pa"), k1=s.number("k1", lo=0.0, unit="Pa"),
                            k2=s.number("k2", lo=0.0), alpha=math.radians(s.number("alpha_deg", lo=-90, hi=90)),
                            beta=math.radians(s.positive("beta_deg", 10.0)),
                            N=s.integer("N", 180, lo=1), kappa=kappa)
    else:
        m = hgo(s.number("c1", lo=0.0, unit="Pa"), s.number("k1", lo=0.0, unit="Pa"), s.number("k2", lo=0.0),
                math.radians(s.number("alpha_deg", lo=-90, hi=90)), kappa=kappa)
    s.allow("kappa").done()
    return m


def material_params(material: Material) -> dict:
    """The parameter mapping of ``material`` in the spelling of :func:`make_material`."""
    kap = {} if material.kappa is None else {"kappa": float(material.kappa)}
    if isinstance(material, NeoHooke):
        return {"c1": float(material.c1), **kap}
    if isinstance(material, IsoExp):
        return {"a1": float(material.a1), "a2": float(material.a2), "a3": float(material.a3), **kap}
    if isinstance(material, FiberDispersion):
        return {"c1": float(material.c1), "k1": float(material.k1), "k2": float(material.k2),
                "alpha_deg": math.degrees(float(material.alpha)), "beta_deg": math.degrees(float(material.beta)),
                "N": int(material.N), **kap}
    if isinstance(material, FiberFamilies) and len(material.angles) == 2:
        return {"c1": float(material.c1), "k1": float(material.k1), "k2": float(material.k2),
                "alpha_deg": math.degrees(float(material.angles[0])), **kap}
    raise InputError(f"no parameter spelling for material {type(material).__name__}")


def model_name(material: Material) -> str:
    if isinstance(material, NeoHooke):
        return "neo-hooke"
    if isinstance(material, IsoExp):
        return "iso-exp"
    if isinstance(material, FiberDispersion):
        return "fiber"
    return "hgo"


def parse_param_options(items: list[str] | None) -> dict:
    """``["a1=2423.3", "N=90"]`` -> {"a1": 2423.3, "N": 90}; errors name the bad item."""
    out: dict = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"--param '{item}': expected NAME=VALUE")
        try:
            v: float | int = int(value) if value.strip().lstrip("+-").isdigit() else float(value)
        except ValueError:
            raise InputError(f"--param {key}: '{value}' is not a number") from None
        if key in out:
            raise InputError(f"--param {key}: given twice")
        out[key] = v
    return out
