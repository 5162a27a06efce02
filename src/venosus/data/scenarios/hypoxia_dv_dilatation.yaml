name: DV dilatation by 60 % (hypoxia)
description: >
  Sec. 2.1.4: during hypoxia the DV dilates by about 60 % along its length (fetal sheep, Kiserud et al.),
  which increases the shunting through the DV.
scale: {D_DVin_mm: 1.6, D_DVout_mm: 1.6}
parameters: {thesis_case: 0}   # not a case of thesis Table 8.4
