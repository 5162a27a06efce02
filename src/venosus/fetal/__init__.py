"""Fetal venous circulation: clinical Doppler indices (chapter 8) and, later, the venous return model.

- :mod:`venosus.clinical.indices`: velocity-profile coefficient h (Eqs. 8.4-8.5), volumetric flow
  (Eq. 8.7), PIV (Eq. 8.8), DPI (Eq. 8.9), time averages (Eq. 8.6), spline extrema (Sec. 8.3.4)
- :mod:`venosus.clinical.traces`: strict CSV readers for measured Vmax / diameter traces
- :mod:`venosus.cli.doppler`: the ``venosus doppler flow`` command
"""
