name: wall, diameter and resistance uncertainty
description: >
  Monte Carlo over the uncertain inputs of the 36-week reference case: the IUV/LPV and DV wall
  parameters within the spread of the four fetal-sheep samples of thesis Table 6.1 (a1, a2, a3
  normal with the table's mean and std, truncated to positive values; mapped to c1, k1, k2 as
  Table 8.2 does), the four diameters +/- 5 % (uniform) and the two lumped resistances
  (normal, 25 % relative std, truncated at 20 % of the base value).
base: reference
monte_carlo:
  samples: 32
  seed: 1
  wall_spread: {table: table_6_1, vessels: [IUV, DV], mapping: table_8_2}
  parameters:
    D_IUV_mm: {relative_range: 0.05}
    D_DVin_mm: {relative_range: 0.05}
    D_DVout_mm: {relative_range: 0.05}
    D_LPV_mm: {relative_range: 0.05}
    Rc_HeR_mmHg_s_ml: {relative_sd: 0.25, low: 0.032}
    Rc_IVC_mmHg_s_ml: {relative_sd: 0.25, low: 0.008}
outputs: [Qsplit_DV_IUV, Q_DV_over_Q_UV, Vmax_DVin_cm_s, PIV_DVin, DPI_DVin, Vmax_DVout_cm_s,
          portocaval_gradient_mmHg, S_cm_s, A_cm_s]
