"""venosus: biomechanics of fetal veins.

Parts (see the thesis chapters cited in each subpackage):

- :mod:`venosus.wall` / :mod:`venosus.fitting`: hyperelastic vein walls (chapters 6-7)
- :mod:`venosus.oned`: 1D compliant-vessel networks (chapter 9)
- :mod:`venosus.lumped`: 0D blocks used as ends of the 1D and 3D models (chapters 8-9)
- :mod:`venosus.threed` / :mod:`venosus.coupling`: 3D CFD/FSI of the DV bifurcation (chapter 8)
- :mod:`venosus.fetal`: the fetal venous return model and clinical indices
"""

__version__ = "0.1.0"
