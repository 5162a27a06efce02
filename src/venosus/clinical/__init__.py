"""Clinical indices of the fetal veins (thesis chapter 8), independent of any model.

- :mod:`venosus.clinical.indices`: h (Eqs. 8.4-8.5), time means (Eq. 8.6), volumetric flow (Eq. 8.7),
  PIV (Eq. 8.8), DPI (Eq. 8.9), spline extrema (Sec. 8.3.4), flow uncertainty
- :mod:`venosus.clinical.sites`: all indices of a site (or a sample volume) from its histories; used
  by the 1D outputs, the 3D post-processing and ``venosus doppler``
- :mod:`venosus.clinical.features`: the S, D and A features of a DV velocity trace (Fig. 2.3a)
- :mod:`venosus.clinical.traces`: strict CSV readers for measured Vmax / diameter traces
- :mod:`venosus.clinical.doppler`: ``venosus doppler flow``'s computation (Eq. 8.7 with uncertainty)
"""
