"""Scenario files: named changes to the 36-week reference case (YAML).

A scenario file::

    name: narrow DV outlet (Table 8.4 case 6)
    description: free text
    gestational_age_weeks: 36      # optional: scale the reference case first (venosus.fetal.gestation)
    parameters:                    # optional: any FetalCase field, in the units its name carries
      D_DVout_mm: 1.6
    scale:                         # optional: multiply fields of the (scaled) case
      D_DVin_mm: 1.6

Built-in scenarios live in ``venosus/data/scenarios/`` and are named by file stem
(``venosus fetal run case6`` or ``venosus fetal run path/to/file.yaml``).

A scenario starts from ``base`` (default :class:`~venosus.fetal.case.FetalCase`, the reference case on
the packaged ends calibration; ``FetalCase().with_ends(...)`` for ``--ends FILE`` / ``--uncalibrated``).
So the calibrated ``Rc_HeR`` is what a scenario's ``scale:`` multiplies and its gestational scaling
scales (the held calibration increment, :func:`venosus.fetal.gestation.scaled_rc_her`: Table 8.3's
part with 1/W, the calibration's excess over it kept), and a scenario whose ``parameters:`` give
``Rc_HeR_mmHg_s_ml`` keeps that value.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from venosus.errors import InputError
from venosus.fetal.case import FIELD_NAMES, FetalCase, case_from_mapping, check_case
from venosus.fetal.gestation import scale_case
from venosus.io.schema import Section, suggest


def builtin_names() -> list[str]:
    """The names of the built-in scenarios (``venosus fetal list``), sorted."""
    d = resources.files("venosus").joinpath("data/scenarios")
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".yaml"))


def load_scenario(ref: str, base: FetalCase | None = None) -> FetalCase:
    """A case from a scenario file path or a built-in scenario name, built on ``base`` (default:
    ``FetalCase()``, the reference case on the packaged ends calibration)."""
    from venosus.io.yaml_file import load_yaml

    path = Path(ref)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return scenario_case(load_yaml(path, "scenario file"), str(path), path.parent, base)
    names = builtin_names()
    if ref not in names:
        raise InputError(f"scenario '{ref}': no such file or built-in scenario{suggest(ref, names)} "
                         f"(built-in: {', '.join(names)})")
    builtin = Path(str(resources.files("venosus").joinpath(f"data/scenarios/{ref}.yaml")))
    return scenario_case(load_yaml(builtin, "scenario file"), f"built-in scenario '{ref}'", None, base)


def scenario_case(data, source: str, base_dir: Path | None = None, base: FetalCase | None = None) -> FetalCase:
    """The case of a scenario mapping: ``base`` (default ``FetalCase()``) scaled to its gestational age,
    then its ``parameters`` and ``scale``."""
    s = Section(data, source)
    case = base or FetalCase()
    if s.has("gestational_age_weeks"):
        case = scale_case(case, s.number("gestational_age_weeks", unit="weeks"))
    name = s.string("name", case.name)
    s.string("description", "")
    if s.has("parameters"):
        case = case_from_mapping(s.raw("parameters"), source, case)
    if s.has("scale"):
        sc = s.section("scale")
        changes = {}
        for key in sc.keys():
            if key not in FIELD_NAMES or isinstance(getattr(case, key), str):
                raise sc.error(key, f"cannot scale '{key}'{suggest(key, FIELD_NAMES)}")
            changes[key] = getattr(case, key) * sc.positive(key)
        sc.done()
        case = case.replace(**changes)
    s.done()
    case = case.replace(name=name)
    if case.ivc_waveform and base_dir is not None and not Path(case.ivc_waveform).is_absolute():
        case = case.replace(ivc_waveform=str(base_dir / case.ivc_waveform))
    return check_case(case, source)
