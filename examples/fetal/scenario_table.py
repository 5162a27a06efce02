"""Run every built-in fetal scenario and print a markdown table of the clinical outputs.

Run: ``.venv/bin/python examples/fetal/scenario_table.py`` (about 2 minutes); the table in
docs/fetal.md was made with it.
"""

from __future__ import annotations

from venosus.fetal.case import FetalCase
from venosus.fetal.outputs import thesis_reference
from venosus.fetal.run import run_case
from venosus.fetal.scenarios import builtin_names, load_scenario

REFERENCE_CASE2 = thesis_reference(FetalCase())  # Table 8.4 case 2 (FSI)

COLUMNS = [("Qsplit_DV_IUV", "Q_DV/Q_IUV", "{:.2f}"), ("Q_DV_over_Q_UV", "Q_DV/Q_UV", "{:.2f}"),
           ("Vmax_DVin_cm_s", "Vmax DVin (cm/s)", "{:.0f}"), ("PIV_DVin", "PIV DVin", "{:.2f}"),
           ("DPI_DVin", "DPI DVin", "{:.3f}"), ("portocaval_gradient_mmHg", "UV-IVC (mmHg)", "{:.2f}"),
           ("p_UV_mmHg", "p_UV (mmHg)", "{:.2f}")]


def main() -> None:
    head = ["scenario"] + [c[1] for c in COLUMNS] + ["S / D / A (cm/s)", "cycles"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    ref = ["thesis case 2 (3D FSI)"] + [COLUMNS[0][2].format(REFERENCE_CASE2["Qsplit_DV_IUV"]),
                                        "0.26", "65", "0.52", "0.07", "", "", "", ""]
    print("| " + " | ".join(ref) + " |")
    for name in builtin_names():
        r = run_case(load_scenario(name))
        o, f = r.outputs, r.features
        cells = [name] + [fmt.format(o[key]) for key, _, fmt in COLUMNS]
        cells += [f"{f['S_cm_s']:.0f} / {f['D_cm_s']:.0f} / {f['A_cm_s']:.0f}", str(o["cycles"])]
        print("| " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
