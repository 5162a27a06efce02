"""The 3D runs' history figure: three panels for the rigid CFD, a fourth with the DV lumen diameters
when the history has them (dv fsi)."""

import numpy as np
import pytest

from venosus.threed.report import DIAMETER_COLUMNS, history_figure


def _history(diameters: bool) -> dict:
    t = np.linspace(0.005, 0.43, 86)
    h = {"t_s": t, "DVin_0_Vmax": 0.5 + 0.1 * np.sin(2 * np.pi * t / 0.43), "DVout_Vmax": 0.3 + 0 * t}
    for k, q in (("IUV", -96.7), ("DV", 54.0), ("LPV", 42.7)):
        h[f"Q_{k}_ml_min"], h[f"P_{k}_mmHg"] = q + 0 * t, 7.0 + 0 * t
    if diameters:
        h |= {k: 1.6 + 0.05 * np.sin(2 * np.pi * t / 0.43) for k in DIAMETER_COLUMNS}
    return h


@pytest.mark.parametrize("diameters, panels", [(False, 3), (True, 4)])
def test_history_figure_has_a_diameter_panel_only_for_a_moving_wall(tmp_path, diameters, panels):
    import matplotlib.image as mpimg

    f = tmp_path / "histories.png"
    history_figure(f, _history(diameters), "case 2")
    height, width = mpimg.imread(f).shape[:2]
    assert width == 8 * 110
    assert height == pytest.approx((2.6 * panels + 1.2) * 110, abs=1)   # figsize height x dpi
