name: raised end-diastolic IVC pressure (deepened A wave)
description: >
  Fig. 2.3c: an increased end-diastolic (atrial) pressure, common in placental compromise, deepens the
  A-wave nadir of the DV velocity. The A wave of the IVC pressure is raised by 3 mmHg.
parameters: {A_wave_extra_mmHg: 3.0, thesis_case: 0}   # not a case of thesis Table 8.4
