"""The fetal venous-return model: the IUV / DV / LPV circulation of chapter 8 as a 1D network.

- :mod:`venosus.fetal.case`: :class:`~venosus.fetal.case.FetalCase`, every input (defaults from
  :mod:`venosus.thesis`: Tables 8.1-8.4 case 2, Sec. 8.2.2)
- :mod:`venosus.fetal.network`: the 1D network of a case (vessels, wall laws, lumped ends)
- :mod:`venosus.fetal.run`: calibration of the unloaded geometry and the run to periodic state
- :mod:`venosus.fetal.outputs`: the clinical outputs of a run (through :mod:`venosus.clinical`)
- :mod:`venosus.fetal.scenarios`, :mod:`venosus.fetal.gestation`: scenario files and gestational scaling

Sweeps of the model are :mod:`venosus.sweep`; its report and figures :mod:`venosus.report`.
"""
