"""Vessel-wall mechanics of fetal veins (thesis chapters 6-7).

- :mod:`~venosus.wall.materials`: strain energies of C with stress and tangent (Eqs. 6.8, 7.16-7.28, 8.12)
- :mod:`~venosus.wall.fibers`: discrete fiber families and the dispersion weights of Eq. 7.25
- :mod:`~venosus.wall.tube`: incompressible thick-walled tube, semi-analytic (Eqs. 6.3-6.5, 7.7-7.14)
- :mod:`~venosus.wall.tube_fe`: nearly incompressible tube by radial finite elements (penalty, Eq. 7.22)
- :mod:`~venosus.wall.pressure_area`: compliance (Eq. 7.1), wave speed (Eq. 7.2), exponential law
  (Eq. 7.3) and :func:`~venosus.wall.pressure_area.tabulated_law` for the 1D solver
- :mod:`~venosus.wall.models`: model names and parameter spellings of the CLI and params.json
- :mod:`~venosus.cli.wall`: ``venosus wall inflate | fit | pwv``

Parameter fitting lives in :mod:`venosus.fitting`.
"""
