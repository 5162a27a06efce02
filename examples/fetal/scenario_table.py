"""Run every built-in fetal scenario and print a markdown table of the clinical outputs.

Run: ``.venv/bin/python examples/fetal/scenario_table.py`` (about 2 minutes; ``--uncalibrated`` for
Table 8.3's raw lumped ends); the tables in docs/fetal.md were made with it. The scenarios run on
the packaged reference calibration of the lumped ends (``venosus.fetal.ends.REFERENCE``: Rc_HeR for
the measured split of the reference case), as ``venosus fetal run`` does. Each row with a thesis
Table 8.4 case (``thesis_case``) shows that row's split, Vmax and PIV at the DV inlet (3D FSI) in the
last column. A scenario the 1D model cannot run is a row that says why.
"""

from __future__ import annotations

import sys

from venosus.errors import ComputationError
from venosus.fetal.case import FetalCase
from venosus.fetal.ends import UNCALIBRATED, choose_ends
from venosus.fetal.outputs import thesis_reference
from venosus.fetal.run import run_case
from venosus.fetal.scenarios import builtin_names, load_scenario

REFERENCE_CASE2 = thesis_reference(FetalCase())  # Table 8.4 case 2 (FSI)

COLUMNS = [("Qsplit_DV_IUV", "Q_DV/Q_IUV", "{:.2f}"), ("Q_DV_over_Q_UV", "Q_DV/Q_UV", "{:.2f}"),
           ("Vmax_DVin_cm_s", "Vmax DVin (cm/s)", "{:.0f}"), ("PIV_DVin", "PIV DVin", "{:.2f}"),
           ("DPI_DVin", "DPI DVin", "{:.3f}"), ("portocaval_gradient_mmHg", "UV-IVC (mmHg)", "{:.2f}"),
           ("p_UV_mmHg", "p_UV (mmHg)", "{:.2f}")]


def thesis_cells(case) -> str:
    """The case's thesis Table 8.4 row (3D FSI): split / Vmax DVin / PIV DVin, or '' for thesis_case 0."""
    ref = thesis_reference(case)
    if not ref:
        return ""
    return (f"case {case.thesis_case}: {ref['Qsplit_DV_IUV']:.2f} / {ref['Vmax_DVin_cm_s']:.0f} / "
            f"{ref['PIV_DVin']:.2f}")


def main(argv: list[str]) -> None:
    ends = choose_ends(uncalibrated="--uncalibrated" in argv)
    base = FetalCase().with_ends(ends)
    print(f"{ends.describe()}\n")
    head = (["scenario"] + [c[1] for c in COLUMNS]
            + ["S / D / A (cm/s)", "cycles", "Rc_HeR (mmHg s/ml)", "thesis: split / Vmax / PIV"])
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    ref = ["thesis case 2 (3D FSI)"] + [COLUMNS[0][2].format(REFERENCE_CASE2["Qsplit_DV_IUV"]),
                                        "0.26", "65", "0.52", "0.07", "", "", "", "", "", ""]
    print("| " + " | ".join(ref) + " |")
    results = {}
    for name in builtin_names():
        case = load_scenario(name, base)
        try:
            r = run_case(case)
        except ComputationError as exc:  # e.g. choked (supercritical) flow in the DV isthmus
            why = f"{type(exc).__name__}: {exc}".replace("|", "\\|")  # |v| in a markdown cell
            cells = [name, f"failed: {why}"] + [""] * (len(head) - 4)
            cells += [f"{case.Rc_HeR_mmHg_s_ml:.3g}", thesis_cells(case)]
            print("| " + " | ".join(cells) + " |", flush=True)
            continue
        o, f = r.outputs, r.features
        results[name] = (o, f)
        cells = [name] + [fmt.format(o[key]) for key, _, fmt in COLUMNS]
        cells += [f"{f['S_cm_s']:.0f} / {f['D_cm_s']:.0f} / {f['A_cm_s']:.0f}", str(o["cycles"]),
                  f"{case.Rc_HeR_mmHg_s_ml:.3g}", thesis_cells(case)]
        print("| " + " | ".join(cells) + " |", flush=True)
    check(results, calibrated=ends is not UNCALIBRATED)


def check(results: dict, calibrated: bool = True) -> None:
    """The table's rows against independent references (the script's final assertion):

    - thesis Table 8.4: PIV at the DV inlet rises with the IVC amplitude (cases 1-3: 0.21 < 0.52 < 0.98)
      while the split falls (0.60 > 0.56 > 0.51); the narrow DV outlet of case 6 lowers the split
      (0.31 against 0.56);
    - on the calibrated ends, the reference case meets the calibration's target, Haugen's measured
      54.2 / 96.7 ml/min (Sec. 8.2.2), within its tolerance 0.005;
    - Eq. 8.21 by hand at 36 weeks: Q_DV / Q_UV = (Q_DV / Q_IUV) x Q0 / Q_UV = split x 96.7 / 205.2
      (the model's Q_IUV is Q0 to its periodicity, 0.2 %);
    - Fig. 2.3 (Kiserud and Acharya): a raised end-diastolic pressure lowers the A-wave velocity, a
      further raised one reverses it (A < 0); a normal waveform has S > D > A > 0.
    """
    o = {name: r[0] for name, r in results.items()}
    f = {name: r[1] for name, r in results.items()}
    assert o["case1"]["PIV_DVin"] < o["case2"]["PIV_DVin"] < o["case3"]["PIV_DVin"]
    assert o["case1"]["Qsplit_DV_IUV"] > o["case2"]["Qsplit_DV_IUV"] > o["case3"]["Qsplit_DV_IUV"]
    assert o["case6"]["Qsplit_DV_IUV"] < o["case2"]["Qsplit_DV_IUV"]
    if calibrated:
        assert abs(o["reference"]["Qsplit_DV_IUV"] - 54.2 / 96.7) <= 0.005, o["reference"]["Qsplit_DV_IUV"]
    for name in ("reference", "case1", "case2", "case3", "case6", "raised_liver_resistance",
                 "raised_end_diastolic_pressure", "reversed_a_wave"):
        want = o[name]["Qsplit_DV_IUV"] * 96.7 / 205.2
        assert abs(o[name]["Q_DV_over_Q_UV"] / want - 1) < 2e-3, (name, o[name]["Q_DV_over_Q_UV"], want)
    ref = f["reference"]
    assert ref["S_cm_s"] > ref["D_cm_s"] > ref["A_cm_s"] > 0
    assert f["raised_end_diastolic_pressure"]["A_cm_s"] < ref["A_cm_s"]
    assert f["reversed_a_wave"]["A_cm_s"] < 0 < f["raised_end_diastolic_pressure"]["A_cm_s"]


if __name__ == "__main__":
    main(sys.argv[1:])
