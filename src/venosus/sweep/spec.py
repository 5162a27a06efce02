"""The sweep file of the fetal model: its schema, read strictly into a :class:`SweepSpec`.

A sweep file (docs/fetal_sweep.md)::

    name: IVC pulsation                 # required
    description: free text              # optional
    base: reference                     # built-in scenario name or scenario file (relative to this file)
    parameters:                         # optional: fixed changes to the base case, every sample
      nodes_per_mm: 2.0
    grid:                               # full factorial, the last parameter varying fastest
      PA_IVC_mmHg: [1.5, 3.0, 4.5]                     # listed values
      D_DVout_mm: {from: 1.6, to: 3.2, steps: 5}       # linspace; spacing: log for geomspace
      D_DVin_mm: {scale: [0.9, 1.0, 1.1]}              # multiples of the base value
      uv_model: [compartment, cord]                    # string fields take lists of strings
    # or
    monte_carlo:
      samples: 64
      seed: 1
      parameters:
        c1_DV_Pa: {normal: {mean: 374.4, sd: 100}}
        D_DVin_mm: {relative_sd: 0.05}                 # normal, mean = base value, sd = 5 % of it
        D_DVout_mm: {relative_range: 0.05}             # uniform within +/- 5 % of the base value
        Rc_HeR_mmHg_s_ml: {uniform: {low: 0.1, high: 0.3}}
        C_HeR_ml_mmHg: {lognormal: {median: 3.0, sigma: 0.2}}   # sigma: std of ln(x)
        Rc_IVC_mmHg_s_ml: {normal: {mean: 0.04, sd: 0.02}, low: 0.01}  # optional truncation low/high
      wall_spread: table_6_1            # or {table: table_6_1, vessels: [IUV, DV], mapping: table_8_2}
    outputs: [Qsplit_DV_IUV, PIV_DVin, Vmax_DVin_cm_s]  # optional: the outputs of the summary

Unknown keys are errors naming the nearest valid key. The samples a spec defines are
:mod:`venosus.sweep.sampling`; the Table 6.1 wall spread is :mod:`venosus.sweep.wall_spread`.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.fetal.case import FIELD_NAMES, FetalCase, case_from_mapping
from venosus.fetal.outputs import OUTPUT_NAMES  # the names clinical_outputs writes
from venosus.sweep.distributions import parse_distribution
from venosus.sweep.wall_spread import WallSpread, parse_wall_spread
from venosus.io.schema import Section, check_number, suggest

#: the DV-inlet waveform features (``FetalResult.features``)
#: the most samples one sweep holds (a bound on memory and on results.jsonl; a run of many samples
#: is spread over calls with --limit)
MAX_SAMPLES = 1_000_000
FEATURE_NAMES = ("S_cm_s", "t_S_s", "D_cm_s", "t_D_s", "A_cm_s", "t_A_s")
#: the summary's outputs when a sweep file names none
DEFAULT_OUTPUTS = ("Qsplit_DV_IUV", "Q_DV_over_Q_UV", "Q_DVin_ml_min", "Vmax_DVin_cm_s", "PIV_DVin",
                   "DPI_DVin", "Vmax_DVout_cm_s", "PIV_DVout", "Q_LPV_ml_min",
                   "portocaval_gradient_mmHg", "S_cm_s", "D_cm_s", "A_cm_s")

_STRING_FIELDS = tuple(f.name for f in fields(FetalCase) if f.type in ("str", str) and f.name != "name")
_INT_FIELDS = tuple(f.name for f in fields(FetalCase) if f.type in ("int", int))
_FLOAT_FIELDS = tuple(n for n in FIELD_NAMES if n not in _STRING_FIELDS + _INT_FIELDS + ("name",))


@dataclass(frozen=True)
class SweepSpec:
    name: str
    source: str                      # the sweep file, for messages
    kind: str                        # grid | monte_carlo
    base_ref: str
    base: FetalCase                  # the base scenario with the fixed ``parameters`` applied
    description: str = ""
    fixed: tuple = ()                # ((field, value), ...) of ``parameters``
    grid: tuple = ()                 # ((field, (values...)), ...)
    samples: int = 0
    seed: int = 0
    distributions: tuple = ()        # ((field, Distribution), ...)
    wall: WallSpread | None = None
    outputs: tuple | None = None
    definition_hash: str = ""

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """The fields a sample changes, in table order."""
        if self.kind == "grid":
            return tuple(n for n, _ in self.grid)
        wall = self.wall.fields() if self.wall else ()
        return tuple(n for n, _ in self.distributions) + wall

    @property
    def summary_outputs(self) -> tuple[str, ...]:
        return self.outputs or DEFAULT_OUTPUTS

    @property
    def size(self) -> int:
        if self.kind == "grid":
            return math.prod(len(v) for _, v in self.grid)
        return self.samples


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file (strict: unknown keys are errors naming the nearest valid key)."""
    from venosus.io.yaml_file import load_yaml

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such sweep file")
    return parse_sweep(load_yaml(path, "sweep file"), str(path), path.parent)


def builtin_sweeps() -> list[str]:
    d = resources.files("venosus").joinpath("data/sweeps")
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".yaml"))


def builtin_sweep_path(name: str) -> Path:
    """The path of a shipped example sweep (``venosus/data/sweeps/NAME.yaml``)."""
    names = builtin_sweeps()
    if name not in names:
        raise InputError(f"sweep '{name}': no such built-in sweep{suggest(name, names)} "
                         f"(built-in: {', '.join(names)})")
    return Path(str(resources.files("venosus").joinpath(f"data/sweeps/{name}.yaml")))


def base_case(ref: str, base_dir: Path | None) -> FetalCase:
    from venosus.fetal.scenarios import load_scenario

    p = Path(ref)
    if base_dir is not None and not p.is_absolute() and (p.suffix in (".yaml", ".yml") or (base_dir / p).exists()):
        p = base_dir / p
        if not p.is_file():
            raise InputError(f"base scenario file {p}: no such file")
        return load_scenario(str(p))
    return load_scenario(ref)


def _canonical(data) -> str:
    return json.dumps(data, sort_keys=True, default=str)


def parse_sweep(data, source: str, base_dir: Path | None = None) -> SweepSpec:
    """A :class:`SweepSpec` from the parsed YAML of a sweep file."""
    s = Section(data, source)
    s.only("name", "description", "base", "parameters", "grid", "monte_carlo", "outputs")
    name = s.string("name")
    description = s.string("description", "")
    base_ref = s.string("base", "reference")
    try:
        base = base_case(base_ref, base_dir)
    except InputError as exc:
        raise InputError(f"{source}: base: {exc}") from None
    fixed = ()
    if s.has("parameters"):
        raw = s.raw("parameters")
        base = case_from_mapping(raw, source, base)
        fixed = tuple((k, getattr(base, k)) for k in (raw or {}))
    kind = s.one_of(("grid", "monte_carlo"))
    outputs = None
    if s.has("outputs"):
        outputs = _outputs(s.sequence("outputs"), source)
    fixed_names = {k for k, _ in fixed}
    extra: dict = {}
    if kind == "grid":
        extra["grid"] = _grid(s.raw("grid"), source, base, fixed_names)
    else:
        extra.update(_monte_carlo(s.raw("monte_carlo"), source, base, fixed_names))
    s.done()
    h = hashlib.sha256(_canonical({"sweep": data, "base": {f: getattr(base, f) for f in FIELD_NAMES}}).encode())
    spec = SweepSpec(name=name, source=source, kind=kind, base_ref=base_ref, base=base,
                     description=description, fixed=fixed, outputs=outputs,
                     definition_hash=h.hexdigest()[:16], **extra)
    return spec


def _outputs(values: list, source: str) -> tuple[str, ...]:
    valid = OUTPUT_NAMES + FEATURE_NAMES
    if not values:
        raise InputError(f"{source}: outputs: empty list (name at least one output, or leave the key out)")
    seen = []
    for i, v in enumerate(values):
        if not isinstance(v, str) or v not in valid:
            raise InputError(f"{source}: outputs[{i}]: unknown output {v!r}{suggest(str(v), valid)} "
                             f"(outputs: {', '.join(valid)})")
        if v in seen:
            raise InputError(f"{source}: outputs[{i}]: '{v}' is listed twice")
        seen.append(v)
    return tuple(seen)


def _field_name(key: str, where: str, allowed: tuple[str, ...], what: str) -> str:
    if key not in allowed:
        if key in FIELD_NAMES:
            raise InputError(f"{where}.{key}: '{key}' cannot be {what}")
        raise InputError(f"{where}.{key}: unknown parameter{suggest(key, FIELD_NAMES)}")
    return key


def _grid(data, source: str, base: FetalCase, fixed_names: set) -> tuple:
    s = Section(data, source, "grid")
    if not s.keys():
        raise s.error(None, "empty grid: list at least one parameter with its values")
    out = []
    for key in s.keys():
        _field_name(key, f"{source}: grid", _FLOAT_FIELDS + _INT_FIELDS + _STRING_FIELDS, "swept")
        if key in fixed_names:
            raise s.error(key, f"'{key}' is both fixed (parameters) and swept (grid)")
        where = f"{source}: grid.{key}"
        raw = s.raw(key)
        if isinstance(raw, dict):
            values = _grid_range(Section(raw, source, f"grid.{key}"), getattr(base, key), key)
        elif isinstance(raw, (list, tuple)):
            values = list(raw)
        else:
            raise InputError(f"{where}: expected a list of values, {{from, to, steps}} or {{scale: [...]}}, "
                             f"got {type(raw).__name__} {raw!r}")
        if not values:
            raise InputError(f"{where}: empty list of values")
        checked = []
        for i, v in enumerate(values):
            w = f"{where}[{i}]"
            if key in _STRING_FIELDS:
                if not isinstance(v, str):
                    raise InputError(f"{w}: expected a string, got {v!r}")
            elif key in _INT_FIELDS:
                if isinstance(v, bool) or not isinstance(v, (int, float)) or float(v) != int(v):
                    raise InputError(f"{w}: expected an integer, got {v!r}")
                v = int(v)
            else:
                v = check_number(v, w)
            if v in checked:
                raise InputError(f"{w}: {v!r} is listed twice")
            checked.append(v)
        out.append((key, tuple(checked)))
    s.done()
    size = int(np.prod([len(v) for _, v in out], dtype=float))
    if size > MAX_SAMPLES:
        raise InputError(f"{source}: grid: {' x '.join(str(len(v)) for _, v in out)} = {size:g} samples; at most "
                         f"{MAX_SAMPLES} (fewer values per parameter)")
    return tuple(out)


def _grid_range(s: Section, base_value, key: str) -> list:
    if key in _STRING_FIELDS:
        raise s.error(None, f"'{key}' is a string field: list its values")
    if s.has("scale"):
        s.only("scale")
        factors = s.sequence("scale")
        vals = [base_value * check_number(f, f"{s._where('scale')}[{i}]", lo=0.0, lo_open=True)
                for i, f in enumerate(factors)]
        s.done()
        return [float(f"{v:.12g}") for v in vals]
    s.only("from", "to", "steps", "spacing")
    a, b = s.number("from"), s.number("to")
    n = s.integer("steps", lo=2, hi=MAX_SAMPLES)
    spacing = s.string("spacing", "linear", choices=("linear", "log"))
    s.done()
    if a == b:
        raise s.error("to", f"{b:g} equals from: a range needs two different ends")
    if spacing == "log":
        if a <= 0 or b <= 0:
            raise s.error(None, f"spacing log needs positive ends, got from {a:g} to {b:g}")
        vals = np.geomspace(a, b, n)
    else:
        vals = np.linspace(a, b, n)
    if key in _INT_FIELDS:
        out = sorted({int(round(v)) for v in vals})
        if len(out) < n:
            raise s.error("steps", f"{n} steps from {a:g} to {b:g} repeat integer values of '{key}'")
        return out
    return [float(f"{v:.12g}") for v in vals]


def _monte_carlo(data, source: str, base: FetalCase, fixed_names: set) -> dict:
    s = Section(data, source, "monte_carlo")
    s.only("samples", "seed", "parameters", "wall_spread")
    samples = s.integer("samples", lo=1, hi=MAX_SAMPLES)
    seed = s.integer("seed", lo=0)
    dists = []
    if s.has("parameters"):
        p = s.section("parameters")
        for key in p.keys():
            _field_name(key, f"{source}: monte_carlo.parameters", _FLOAT_FIELDS, "sampled (not a real number)")
            if key in fixed_names:
                raise p.error(key, f"'{key}' is both fixed (parameters) and sampled (monte_carlo)")
            p.raw(key)
            dists.append((key, parse_distribution(p.data[key], source, f"monte_carlo.parameters.{key}", key,
                                             getattr(base, key))))
        p.done()
    wall = None
    if s.has("wall_spread"):
        wall = parse_wall_spread(s.raw("wall_spread"), source)
        for f in wall.fields():
            if f in dict(dists):
                raise InputError(f"{source}: monte_carlo.parameters.{f}: also sampled by wall_spread "
                                 f"(remove one of the two)")
            if f in fixed_names:
                raise InputError(f"{source}: parameters.{f}: also sampled by monte_carlo.wall_spread")
    if not dists and wall is None:
        raise s.error(None, "nothing to sample: give parameters and/or wall_spread")
    s.done()
    return {"samples": samples, "seed": seed, "distributions": tuple(dists), "wall": wall}
