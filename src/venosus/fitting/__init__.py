"""Fitting wall models to inflation(-extension) data (thesis chapters 6-7).

- :mod:`~venosus.fitting.data`: strict CSV reader, units in the column names
- :mod:`~venosus.fitting.geometry`: unloaded Ri (Sec. 6.2.1) and wall thickness
- :mod:`~venosus.fitting.chapter6`: isotropic model, Alg. 1 and the direct fit (Eq. 6.17)
- :mod:`~venosus.fitting.chapter7`: fiber model, Alg. 2 and the direct fit (Eqs. 7.29-7.33)
- :mod:`~venosus.fitting.uncertainty`: global stage, bootstrap, linearised errors, identifiability
- :mod:`~venosus.fitting.population`: mean and std over specimens (Tables 6.1, 7.1)
- :mod:`~venosus.fitting.result`: the fit result and params.json
"""
