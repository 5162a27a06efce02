"""Which lumped ends a fetal case starts from: the reference-case calibration of the 1D model.

The thesis chose its lumped set so that the reference case gives the measured flow split
Q_DV/Q_IUV = 0.56 (Sec. 8.2.2, "Lumped models", last paragraph). The 1D model is calibrated the
same way, on the same quantity as the 3D model (:mod:`venosus.threed.calibration`): the HeR
Windkessel's resistance ``Rc_HeR`` (:mod:`venosus.fetal.calibration`, ``venosus fetal calibrate``).
The 1D model's matched ends have its own characteristic impedance Zc = rho c/A (the tube laws of
:mod:`venosus.fetal.tube_laws`), so its calibrated Rc_HeR is its own, not the 3D model's.

This module reads and checks a calibration file (:data:`FORMAT`, :func:`load_ends`) and holds, read
once when it is imported, the calibration the package ships (:data:`REFERENCE`, the file
:data:`PACKAGED`): :class:`venosus.fetal.case.FetalCase` takes its default ``Rc_HeR_mmHg_s_ml``
from it, so the reference case and every scenario built on it run on the calibrated ends.
:data:`UNCALIBRATED` is Table 8.3's raw value (``--uncalibrated``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from venosus.errors import InputError
from venosus.thesis import INPUTS

FORMAT = "venosus-fetal-ends"
FORMAT_VERSION = 1
#: the adjusted quantity (a FetalCase field, mmHg s/ml), the same as the 3D calibration's
QUANTITY = "Rc_HeR_mmHg_s_ml"
#: the largest Rc_HeR a case takes (mmHg s/ml; venosus.fetal.case.FIELD_RANGES uses it)
RC_HER_MAX = 100.0
#: the calibration shipped with the package, inside ``venosus/``; made by the command of :data:`COMMAND`
PACKAGED = "data/calibration/fetal_ends_reference.json"
PACKAGED_SOURCE = f"venosus/{PACKAGED}"
COMMAND = f"venosus fetal calibrate --out src/venosus/{PACKAGED}"
#: the ``source`` of the raw Table 8.3 ends
UNCALIBRATED_SOURCE = "uncalibrated"


@dataclass(frozen=True)
class EndsCalibration:
    """The ends a case starts from: ``source`` (a calibration file, ``venosus/...`` for the packaged one,
    or ``"uncalibrated"``), its ``Rc_HeR_mmHg_s_ml`` and, for a file, the split it was calibrated to
    (``target_split``) and the split its last run measured (``split``)."""

    source: str
    Rc_HeR_mmHg_s_ml: float
    target_split: float | None = None
    split: float | None = None

    def describe(self) -> str:
        """One line for a terminal: where the ends come from and their Rc_HeR."""
        if self.source == UNCALIBRATED_SOURCE:
            return f"uncalibrated lumped ends (Table 8.3 Rc_HeR = {self.Rc_HeR_mmHg_s_ml:g} mmHg s/ml)"
        return (f"calibrated lumped ends: Rc_HeR = {self.Rc_HeR_mmHg_s_ml:.4g} mmHg s/ml from {self.source} "
                f"(reference split {self.split:.3f}, target {self.target_split:.4f})")


#: Table 8.3's raw HeR resistance
UNCALIBRATED = EndsCalibration(UNCALIBRATED_SOURCE, INPUTS.Rc_HeR_mmHg_s_ml)


def _number(data: dict, key: str, shown: str, lo: float, hi: float, what: str) -> float:
    v = data.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not lo < v <= hi:
        raise InputError(f"{shown}: {key} = {v!r}: expected {what}")
    return float(v)


def parse_ends(data, shown: str) -> EndsCalibration:
    """An :class:`EndsCalibration` from the JSON object of a calibration file (``shown`` names it)."""
    if not isinstance(data, dict):
        raise InputError(f"{shown}: not a venosus fetal ends calibration (expected a JSON object with "
                         f"\"format\": \"{FORMAT}\")")
    if data.get("format") == "venosus-dv-ends":
        raise InputError(f"{shown}: a calibration of the 3D model ('venosus dv calibrate'); the 1D model has "
                         f"its own Zc and its own calibration (expected \"format\": \"{FORMAT}\", made by "
                         f"'venosus fetal calibrate')")
    if data.get("format") != FORMAT:
        raise InputError(f"{shown}: not a venosus fetal ends calibration (expected \"format\": \"{FORMAT}\", "
                         f"got {data.get('format')!r})")
    if data.get("format_version") != FORMAT_VERSION:
        raise InputError(f"{shown}: format_version {data.get('format_version')!r}: expected {FORMAT_VERSION}")
    if data.get("converged") is not True:
        raise InputError(f"{shown}: this calibration did not converge (\"converged\": {data.get('converged')!r}, "
                         f"expected true); rerun 'venosus fetal calibrate'")
    rc = _number(data, QUANTITY, shown, 0.0, RC_HER_MAX, f"a number > 0 and <= {RC_HER_MAX:g} (mmHg s/ml)")
    target = _number(data, "target_split", shown, 0.0, 1.0, "a flow split Q_DV/Q_IUV between 0 and 1")
    split = _number(data, "split", shown, 0.0, 1.0, "a flow split Q_DV/Q_IUV between 0 and 1")
    return EndsCalibration(shown, rc, target, split)


def load_ends(path=None, flag: str = "--ends") -> EndsCalibration:
    """A calibration file (default: the packaged reference one, :data:`PACKAGED`); a missing, unreadable
    or malformed file is a one-line :class:`~venosus.errors.InputError` naming the flag and the file."""
    if path is None:
        shown = PACKAGED_SOURCE
        text = resources.files("venosus").joinpath(PACKAGED).read_text()
        where = shown
    else:
        shown = str(path)
        where = f"{flag} {shown}"
        if not shown.strip():
            raise InputError(f"{flag} '': expected the path of a calibration file ('venosus fetal calibrate --out')")
        try:
            text = Path(path).read_text()
        except OSError as exc:
            raise InputError(f"{where}: cannot read it ({exc.strerror or exc}); expected a calibration file "
                             f"written by 'venosus fetal calibrate'") from None
        except UnicodeDecodeError:
            raise InputError(f"{where}: not a text file (expected JSON written by 'venosus fetal calibrate')") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{where}: line {exc.lineno}: not JSON ({exc.msg}); expected a calibration file "
                         f"written by 'venosus fetal calibrate'") from None
    cal = parse_ends(data, where)
    return EndsCalibration(shown, cal.Rc_HeR_mmHg_s_ml, cal.target_split, cal.split)


def choose_ends(ends_file: str | None = None, uncalibrated: bool = False) -> EndsCalibration:
    """The ends of ``--ends FILE`` / ``--uncalibrated`` (default: the packaged :data:`REFERENCE`)."""
    if uncalibrated and ends_file:
        raise InputError(f"--ends {ends_file} and --uncalibrated: give one of them, not both")
    if uncalibrated:
        return UNCALIBRATED
    if ends_file is not None:
        return load_ends(ends_file)
    return REFERENCE


#: the packaged reference calibration, read once at import: FetalCase's default Rc_HeR_mmHg_s_ml
REFERENCE = load_ends()
