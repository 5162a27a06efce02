"""venosus: biomechanics of fetal veins (Leinan 2012).

Packages, in the order of the data flow (each imports only those above it; ``tests/test_architecture.py``
checks it):

- :mod:`venosus.units`, :mod:`venosus.errors`, :mod:`venosus.io`: unit factors, error types, strict
  YAML/CSV/JSON reading and writing
- :mod:`venosus.thesis`: the thesis' tables, read once into typed records
- :mod:`venosus.lumped`: 0D blocks and the IVC forcing (Eq. 8.22), ends of the 1D and 3D models
- :mod:`venosus.clinical`: h, flow, PIV, DPI and the Doppler features (Eqs. 8.3-8.9), model-free
- :mod:`venosus.wall` / :mod:`venosus.fitting`: hyperelastic vein walls and their fits (chapters 6-7)
- :mod:`venosus.oned`: 1D compliant-vessel networks (chapter 9)
- :mod:`venosus.threed`: geometry, meshes and rigid CFD of the IUV / DV / LPV bifurcation (chapter 8)
- :mod:`venosus.fetal`: the fetal venous-return model and its scenarios
- :mod:`venosus.sweep` / :mod:`venosus.report`: parameter sweeps of the fetal model, and its report
- :mod:`venosus.cli`: the ``venosus`` command, one subcommand per part
"""

__version__ = "0.1.0"
