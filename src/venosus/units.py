"""Unit conversions. SI inside venosus; clinical units only at input and output (named in keys)."""

MMHG = 133.322387415          #: 1 mmHg in Pa (conventional millimetre of mercury)
ML = 1.0e-6                   #: 1 ml in m^3
ML_PER_MIN = ML / 60.0        #: 1 ml/min in m^3/s
MMHG_S_PER_ML = MMHG / ML     #: 1 mmHg s/ml in Pa s/m^3
ML_PER_MMHG = ML / MMHG       #: 1 ml/mmHg in m^3/Pa
CP = 1.0e-3                   #: 1 cP in Pa s
MM = 1.0e-3                   #: 1 mm in m
MS = 1.0e-3                   #: 1 ms in s
