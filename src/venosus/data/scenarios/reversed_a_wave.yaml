name: reversed A wave
description: >
  Fig. 2.3d: further deterioration reverses the DV flow during atrial contraction. The A wave of the IVC
  pressure is raised by 8 mmHg.
parameters: {A_wave_extra_mmHg: 8.0, thesis_case: 0}   # not a case of thesis Table 8.4
