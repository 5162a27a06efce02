name: raised liver resistance
description: >
  Fig. 2.3b: a raised portocaval pressure gradient (e.g. liver disease, anaemia) increases the DV flow
  velocities. The right-liver-lobe resistance Rc of the HeR Windkessel is raised four-fold.
scale: {Rc_HeR_mmHg_s_ml: 4.0}
parameters: {thesis_case: 0}   # not a case of thesis Table 8.4
