"""The result of a wall fit and its params.json form (SI units), readable back by ``wall inflate``.

params.json::

    {"model": "iso-exp", "params": {"a1": ..., "a2": ..., "a3": ...},
     "geometry": {"Ri": ..., "Ro": ...}, "lambda_z": 1.0, "rms_pressure_Pa": ..., "converged": true,
     "method": ..., "iterations": ..., "fit": {...}, "residuals": {...}, "uncertainty": {...}}
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.io.schema import Section
from venosus.wall.materials import Material
from venosus.wall.models import make_material, material_params, model_name
from venosus.wall.tube import TubeGeometry


@dataclass(frozen=True)
class FitResult:
    material: Material
    geometry: TubeGeometry
    lambda_z: float
    method: str
    converged: bool
    iterations: int
    rms_pressure_Pa: float  # RMS of p_exp - p_mod(ri_exp) (exact equilibrium)
    objective: float  # the minimised objective (Eq. 6.17 in Pa^2, or Eq. 7.30)
    residuals: dict = field(default_factory=dict)  # arrays, SI
    info: dict = field(default_factory=dict)  # method specific scalars (eps_mmHg, omega, eps_r, ...)
    uncertainty: object | None = None

    @property
    def model(self) -> str:
        return model_name(self.material)

    @property
    def params(self) -> dict:
        return material_params(self.material)

    def to_json(self) -> dict:
        def clean(v):
            if isinstance(v, np.ndarray):
                return [float(x) for x in v]
            if isinstance(v, (np.floating, np.integer)):
                return v.item()
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            return v

        return clean({
            "model": self.model, "params": self.params,
            "geometry": {"Ri": float(self.geometry.Ri), "Ro": float(self.geometry.Ro)},
            "lambda_z": float(self.lambda_z), "rms_pressure_Pa": float(self.rms_pressure_Pa),
            "converged": bool(self.converged), "method": self.method, "iterations": int(self.iterations),
            "objective": float(self.objective), "fit": self.info, "residuals": self.residuals,
            "uncertainty": None if self.uncertainty is None else self.uncertainty.as_dict(),
        })

    def write(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_json(), indent=2) + "\n", encoding="utf-8")


@dataclass(frozen=True)
class ParamsFile:
    """What ``wall inflate --params-file`` needs from a params.json."""

    material: Material
    geometry: TubeGeometry
    lambda_z: float


def read_params_file(path: str | Path) -> ParamsFile:
    source = str(path)
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"{source}: cannot read ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{source}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    s = Section(data, source)
    model = s.string("model")
    material = make_material(model, s.raw("params"), source)
    g = s.section("geometry")
    geometry = TubeGeometry(g.positive("Ri", unit="m"), g.positive("Ro", unit="m"))
    g.done()
    lz = s.positive("lambda_z")
    # the remaining keys are the fit report; they are read here so that done() accepts them
    for k in ("rms_pressure_Pa", "converged", "method", "iterations", "objective", "fit", "residuals",
              "uncertainty"):
        s.raw(k, None)
    s.done()
    return ParamsFile(material, geometry, lz)
