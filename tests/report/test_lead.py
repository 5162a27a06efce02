"""The first lines of the demo and of report.html say what is compared with what and why it departs."""

from __future__ import annotations

import pytest

from venosus.fetal.case import FetalCase
from venosus.fetal.run import run_case
from venosus.report.data import comparison_rows, lead


@pytest.fixture(scope="module")
def fres():
    return run_case(FetalCase())


def test_lead_names_the_reference_and_the_largest_departures(fres):
    what, why = lead(fres)
    assert "thesis Table 8.4, case 2 (3D FSI" in what and "last cardiac cycle" in what
    rows = [r for r in comparison_rows(fres) if not r["shared_input"]]
    worst = max(rows, key=lambda r: abs(r["relative_difference"]))
    # the largest departure is named with both values, and the reason of its kind follows it
    assert why.startswith(f"Largest departures: {worst['key']} ")
    assert f"{100 * worst['relative_difference']:+.0f} %" in why
    assert "Why the 1D model differs" in why
    # the diameter departures (DPI) quote the run's own mean DV pressures, not a fixed number
    o = fres.outputs
    assert "DPI_DVin" in why and f"stiff at the run's mean DV pressures, {o['p_DVout_mmHg']:.1f}-" \
        f"{o['p_DVin_mmHg']:.1f} mmHg" in why


def test_lead_without_a_thesis_row_says_model_only():
    res = run_case(FetalCase(thesis_case=0, max_cycles=40))
    what, why = lead(res)
    assert what.startswith("The 1D model alone") and why == ""
