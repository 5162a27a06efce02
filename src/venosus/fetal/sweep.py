"""Sweep files of the fetal model: a parameter grid or a Monte Carlo sample of the uncertain inputs.

This module is pure: it reads a sweep file, draws the samples and builds one validated
:class:`~venosus.fetal.case.FetalCase` per sample. Running them (Dask, incremental files, resume) is
:mod:`venosus.fetal.sweep_runner`. A sweep file::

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

Sampling. Every Monte Carlo parameter has its own random stream, seeded by ``(seed, name)``, and each
value is the inverse CDF of one uniform draw (truncation is exact, not by rejection). So adding a
parameter does not change the values of the others, and raising ``samples`` keeps the first samples
unchanged (a resumed sweep with more samples reuses them).

Wall spread (thesis Table 6.1, embedded as ``venosus/data/table_6_1.csv``). For each vessel (IUV:
the IUV/LPV material; DV), a1, a2 and a3 are drawn independently from normal distributions with
the Table 6.1 mean and std, truncated to positive values, and mapped to the chapter-8 parameters of
Eq. 8.12, ``psi = c1 (I1-3) + k1/(2 k2) (exp(k2 (I1-3)^2) - 1)``:

* ``mapping: table_8_2`` (default): c1 = a1, k1 = a2, k2 = a3. This is how the thesis carried the
  Table 6.1 means into Table 8.2 (IUV 1320.5, 702.0, 5.5; DV 374.4, 1128.9, 6.2), so the sample is
  centred on the reference case;
* ``mapping: energy``: c1 = a1, k1 = 2 a2 a3, k2 = a3, the identity that makes Eq. 8.12 the same
  energy as Eq. 6.8 (:meth:`venosus.wall.materials.IsoExp.from_ck`). At the means it gives k1 = 7.8
  kPa (IUV) and 13.9 kPa (DV), a stiffer wall than the reference case.
"""

from __future__ import annotations

import csv
import hashlib
import itertools
import json
import math
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.fetal.case import FIELD_NAMES, FetalCase, case_from_mapping, check_case
from venosus.fetal.outputs import OUTPUT_NAMES  # the names clinical_outputs writes
from venosus.io.schema import Section, check_number, suggest

#: the DV-inlet waveform features (``FetalResult.features``)
FEATURE_NAMES = ("S_cm_s", "t_S_s", "D_cm_s", "t_D_s", "A_cm_s", "t_A_s")
#: the summary's outputs when a sweep file names none
DEFAULT_OUTPUTS = ("Qsplit_DV_IUV", "Q_DV_over_Q_UV", "Q_DVin_ml_min", "Vmax_DVin_cm_s", "PIV_DVin",
                   "DPI_DVin", "Vmax_DVout_cm_s", "PIV_DVout", "Q_LPV_ml_min",
                   "portocaval_gradient_mmHg", "S_cm_s", "D_cm_s", "A_cm_s")

_STRING_FIELDS = tuple(f.name for f in fields(FetalCase) if f.type in ("str", str) and f.name != "name")
_INT_FIELDS = tuple(f.name for f in fields(FetalCase) if f.type in ("int", int))
_FLOAT_FIELDS = tuple(n for n in FIELD_NAMES if n not in _STRING_FIELDS + _INT_FIELDS + ("name",))
_DISTRIBUTIONS = ("normal", "uniform", "lognormal", "relative_sd", "relative_range")
WALL_MAPPINGS = ("table_8_2", "energy")
DEFAULT_WALL_MAPPING = "table_8_2"
WALL_VESSELS = ("IUV", "DV")
WALL_TABLES = ("table_6_1",)


# -- Table 6.1 ---------------------------------------------------------------------------------------
def table_6_1() -> list[dict]:
    """The rows of thesis Table 6.1 (``venosus/data/table_6_1.csv``): vessel, sample, Ri_mm, a1_Pa,
    a2_Pa, a3, eps_mmHg; ``sample`` is 1-4, ``mean`` or ``std``."""
    text = resources.files("venosus").joinpath("data/table_6_1.csv").read_text()
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    rows = []
    for r in csv.DictReader(lines):
        rows.append({k: (v if k in ("vessel", "sample") else float(v)) for k, v in r.items()})
    return rows


def wall_statistics(vessel: str) -> dict[str, tuple[float, float]]:
    """``{"a1": (mean, std), "a2": ..., "a3": ...}`` of one vessel (IUV or DV) from Table 6.1."""
    rows = {r["sample"]: r for r in table_6_1() if r["vessel"] == vessel}
    return {a: (rows["mean"][col], rows["std"][col]) for a, col in
            (("a1", "a1_Pa"), ("a2", "a2_Pa"), ("a3", "a3"))}


def wall_fields(vessel: str) -> tuple[str, str, str]:
    """The FetalCase fields (c1, k1, k2) of a Table 6.1 vessel (IUV covers the IUV and LPV)."""
    return f"c1_{vessel}_Pa", f"k1_{vessel}_Pa", f"k2_{vessel}"


def map_wall(a1, a2, a3, mapping: str = DEFAULT_WALL_MAPPING):
    """Chapter-6 (a1, a2, a3) -> chapter-8 (c1, k1, k2); see the module docstring for the mappings."""
    if mapping == "table_8_2":
        return a1, a2, a3
    if mapping == "energy":
        return a1, 2.0 * np.asarray(a2) * np.asarray(a3), a3
    raise InputError(f"wall mapping '{mapping}' is not one of {', '.join(WALL_MAPPINGS)}")


# -- distributions -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Distribution:
    """A (possibly truncated) normal, uniform or lognormal distribution, sampled by inverse CDF."""

    kind: str             # normal | uniform | lognormal
    a: float              # normal: mean; uniform: low; lognormal: median
    b: float              # normal: sd; uniform: high; lognormal: sigma (std of ln x)
    low: float | None = None
    high: float | None = None

    def describe(self) -> str:
        names = {"normal": ("mean", "sd"), "uniform": ("low", "high"), "lognormal": ("median", "sigma")}[self.kind]
        text = f"{self.kind}({names[0]}={self.a:g}, {names[1]}={self.b:g})"
        if self.low is not None or self.high is not None:
            text += f" truncated to [{'-inf' if self.low is None else f'{self.low:g}'}, " \
                    f"{'inf' if self.high is None else f'{self.high:g}'}]"
        return text

    def _cdf_bounds(self) -> tuple[float, float]:
        from scipy.special import ndtr

        lo, hi = self.low, self.high
        if self.kind == "uniform":
            return 0.0, 1.0
        if self.kind == "lognormal":
            z = lambda x: (math.log(x) - math.log(self.a)) / self.b if x > 0 else -math.inf  # noqa: E731
        else:
            z = lambda x: (x - self.a) / self.b  # noqa: E731
        return (0.0 if lo is None else float(ndtr(z(lo))), 1.0 if hi is None else float(ndtr(z(hi))))

    def ppf(self, u) -> np.ndarray:
        """Values at the uniform variates ``u`` in [0, 1) (the truncated range's inverse CDF)."""
        from scipy.special import ndtri

        u = np.asarray(u, dtype=float)
        if self.kind == "uniform":
            lo = self.a if self.low is None else max(self.a, self.low)
            hi = self.b if self.high is None else min(self.b, self.high)
            return lo + u * (hi - lo)
        pa, pb = self._cdf_bounds()
        p = pa + u * (pb - pa)
        p = np.clip(p, np.nextafter(pa, 1.0) if pa > 0 else np.nextafter(0.0, 1.0),
                    np.nextafter(pb, 0.0))
        z = ndtri(p)
        x = self.a + self.b * z if self.kind == "normal" else self.a * np.exp(self.b * z)
        if self.low is not None:
            x = np.maximum(x, self.low)
        if self.high is not None:
            x = np.minimum(x, self.high)
        return x

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return self.ppf(rng.random(n))


def stream(seed: int, name: str) -> np.random.Generator:
    """The random stream of one named parameter: independent of the other parameters and prefix-stable
    in the number of samples."""
    tag = int.from_bytes(hashlib.sha256(name.encode()).digest()[:8], "little")
    return np.random.default_rng([int(seed), tag])


def _distribution(data, source: str, path: str, name: str, base_value: float) -> Distribution:
    s = Section(data, source, path)
    s.only(*_DISTRIBUTIONS, "low", "high")
    kind = s.one_of(_DISTRIBUTIONS)
    low = s.number("low") if s.has("low") else None
    high = s.number("high") if s.has("high") else None
    if kind in ("relative_sd", "relative_range") and base_value == 0:
        raise s.error(kind, f"a relative spread needs a non-zero base value; {name} is 0 in the base case "
                            f"(give normal or uniform)")
    if kind == "relative_sd":
        r = s.positive(kind)
        d = Distribution("normal", base_value, r * abs(base_value), low, high)
    elif kind == "relative_range":
        r = s.number(kind, lo=0.0, hi=1.0, lo_open=True, hi_open=True)
        d = Distribution("uniform", base_value * (1 - r), base_value * (1 + r), low, high)
    else:
        p = s.section(kind)
        if kind == "normal":
            p.only("mean", "sd")
            d = Distribution("normal", p.number("mean"), p.positive("sd"), low, high)
        elif kind == "uniform":
            p.only("low", "high")
            lo, hi = p.number("low"), p.number("high")
            if not hi > lo:
                raise p.error("high", f"{hi:g} must be above low = {lo:g}")
            d = Distribution("uniform", lo, hi, low, high)
        else:
            p.only("median", "sigma")
            d = Distribution("lognormal", p.positive("median"), p.positive("sigma"), low, high)
        p.done()
    s.done()
    where = f"{source}: {path}"
    if low is not None and high is not None and not high > low:
        raise InputError(f"{where}.high: {high:g} must be above low = {low:g}")
    if d.kind == "uniform":
        lo = d.a if low is None else max(d.a, low)
        hi = d.b if high is None else min(d.b, high)
        if not hi > lo:
            raise InputError(f"{where}: the truncation [{low}, {high}] leaves nothing of {d.describe()}")
    else:
        pa, pb = d._cdf_bounds()
        if not pb - pa > 1e-12:
            raise InputError(f"{where}: the truncation leaves (almost) no probability of {d.describe()}")
    return d


# -- the sweep file ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class WallSpread:
    table: str = "table_6_1"
    vessels: tuple = WALL_VESSELS
    mapping: str = DEFAULT_WALL_MAPPING

    def fields(self) -> tuple[str, ...]:
        return tuple(f for v in self.vessels for f in wall_fields(v))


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


@dataclass(frozen=True)
class Sample:
    index: int
    parameters: dict                 # the fields this sample sets, {name: value}
    case: FetalCase
    key: str                         # hash of every input of the case (resume check)


def case_key(case: FetalCase) -> str:
    """A hash of every input of a case except its name: equal keys run the same model."""
    d = {f: getattr(case, f) for f in FIELD_NAMES if f != "name"}
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file (strict: unknown keys are errors naming the nearest valid key)."""
    from venosus.oned.config import load_yaml

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such sweep file")
    return parse_sweep(load_yaml(path), str(path), path.parent)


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


def _base_case(ref: str, base_dir: Path | None) -> FetalCase:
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
        base = _base_case(base_ref, base_dir)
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
    n = s.integer("steps", lo=2)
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
    samples = s.integer("samples", lo=1)
    seed = s.integer("seed", lo=0)
    dists = []
    if s.has("parameters"):
        p = s.section("parameters")
        for key in p.keys():
            _field_name(key, f"{source}: monte_carlo.parameters", _FLOAT_FIELDS, "sampled (not a real number)")
            if key in fixed_names:
                raise p.error(key, f"'{key}' is both fixed (parameters) and sampled (monte_carlo)")
            p.raw(key)
            dists.append((key, _distribution(p.data[key], source, f"monte_carlo.parameters.{key}", key,
                                             getattr(base, key))))
        p.done()
    wall = None
    if s.has("wall_spread"):
        wall = _wall_spread(s.raw("wall_spread"), source)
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


def _wall_spread(raw, source: str) -> WallSpread:
    where = f"{source}: monte_carlo.wall_spread"
    if isinstance(raw, str):
        if raw not in WALL_TABLES:
            raise InputError(f"{where}: '{raw}' is not one of {', '.join(WALL_TABLES)}{suggest(raw, WALL_TABLES)}")
        return WallSpread(table=raw)
    s = Section(raw, source, "monte_carlo.wall_spread")
    s.only("table", "vessels", "mapping")
    table = s.string("table", "table_6_1", choices=WALL_TABLES)
    mapping = s.string("mapping", DEFAULT_WALL_MAPPING, choices=WALL_MAPPINGS)
    vessels = s.sequence("vessels", list(WALL_VESSELS))
    if not vessels:
        raise s.error("vessels", "empty list (expected some of IUV, DV)")
    for i, v in enumerate(vessels):
        if v not in WALL_VESSELS:
            raise InputError(f"{where}.vessels[{i}]: {v!r} is not one of {', '.join(WALL_VESSELS)}"
                             f"{suggest(str(v), WALL_VESSELS)}")
    if len(set(vessels)) != len(vessels):
        raise s.error("vessels", f"a vessel is listed twice: {vessels}")
    s.done()
    return WallSpread(table=table, vessels=tuple(vessels), mapping=mapping)


# -- samples -----------------------------------------------------------------------------------------
def draw(spec: SweepSpec, n: int | None = None) -> dict[str, np.ndarray]:
    """The Monte Carlo values ``{field: array (n,)}`` (default n = ``spec.samples``); no cases built."""
    if spec.kind != "monte_carlo":
        raise InputError(f"{spec.source}: draw() is for a monte_carlo sweep")
    n = spec.samples if n is None else n
    out = {name: d.draw(stream(spec.seed, name), n) for name, d in spec.distributions}
    if spec.wall is not None:
        for vessel in spec.wall.vessels:
            st = wall_statistics(vessel)
            a = {k: Distribution("normal", m, sd, low=0.0).draw(stream(spec.seed, f"{spec.wall.table}:{vessel}:{k}"), n)
                 for k, (m, sd) in st.items()}
            for f, v in zip(wall_fields(vessel), map_wall(a["a1"], a["a2"], a["a3"], spec.wall.mapping)):
                out[f] = np.asarray(v, dtype=float)
    return out


def grid_points(spec: SweepSpec) -> list[dict]:
    """The grid's points in order (full factorial, the last parameter varying fastest)."""
    names = [n for n, _ in spec.grid]
    return [dict(zip(names, combo)) for combo in itertools.product(*(v for _, v in spec.grid))]


def expand(spec: SweepSpec) -> list[Sample]:
    """Every sample as a validated case; a value making an invalid case is an :class:`InputError`
    naming the sample index and the parameter."""
    if spec.kind == "grid":
        points = grid_points(spec)
    else:
        values = draw(spec)
        points = [{k: float(v[i]) for k, v in values.items()} for i in range(spec.samples)]
    samples = []
    for i, params in enumerate(points):
        where = f"{spec.source}: sample {i} ({_show(params)})"
        case = spec.base.replace(name=f"{spec.name} #{i}", **params)
        try:
            check_case(case, where)
        except InputError as exc:
            raise InputError(f"{exc} [sample {i} of the {spec.kind.replace('_', ' ')}; change the sweep "
                             f"so that every sample is a valid case]") from None
        samples.append(Sample(i, params, case, case_key(case)))
    return samples


def _show(params: dict) -> str:
    return ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in params.items())
