"""Figures of the wall part: data and model of a fit (Figs. 6.2, 7.5), wave speed (Fig. 7.7)."""

from __future__ import annotations

import numpy as np

from venosus.units import MMHG


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_fit(result, path) -> None:
    """Pressure versus inner radius (and versus change of reduced axial force when measured):
    data as dots, the fitted model as a line."""
    from venosus.wall.tube import inflate

    plt = _plt()
    r = result.residuals
    p, ri = np.asarray(r["p_Pa"]), np.asarray(r["ri_m"])
    has_F = "Fz_N" in r
    pm = np.linspace(0.0, float(np.max(p)), 60)
    model = inflate(result.material, result.geometry, result.lambda_z, pm)
    fig, axes = plt.subplots(2 if has_F else 1, 1, figsize=(5, 6 if has_F else 3.6), squeeze=False)
    ax = axes[0, 0]
    ax.plot(ri * 1e3, p / MMHG, "o", ms=4, label="data")
    ax.plot(model.ri * 1e3, pm / MMHG, "-", label=f"{result.model} ({result.method})")
    ax.set_xlabel("inner radius r_i (mm)")
    ax.set_ylabel("pressure p_i (mmHg)")
    ax.legend(fontsize=8)
    if has_F:
        F = np.asarray(r["Fz_N"])
        Fm = np.asarray(r["Fz_model_N"])
        ax = axes[1, 0]
        ax.plot((F - F.mean()) * 1e3, p / MMHG, "o", ms=4, label="data")
        # model dF = Fz_mod - mean of Fz_mod over the data pressures, as in Eq. 7.29
        ax.plot((model.Fz - Fm.mean()) * 1e3, pm / MMHG, "-", label="model")
        ax.set_xlabel("change of reduced axial force dF_z (mN)")
        ax.set_ylabel("pressure p_i (mmHg)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_pwv(pa, path) -> None:
    """Bramwell-Hill wave speed (Eq. 7.2) against lumen pressure."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot(pa.p / MMHG, pa.c, "-")
    ax.set_xlabel("lumen pressure p_i (mmHg)")
    ax.set_ylabel("wave speed c (m/s)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
