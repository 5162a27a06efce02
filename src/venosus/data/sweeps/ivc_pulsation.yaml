name: IVC pulsation amplitude
description: >
  The reference case (36 weeks) with the amplitude of the IVC pressure pulsation (Eq. 8.22) swept
  from 1.5 to 4.5 mmHg, as in the IVC-pulsation study of chapter 8: how the DV inlet velocity, its
  pulsatility index and the DV shunt fraction follow the atrial pressure wave.
base: reference
grid:
  PA_IVC_mmHg: {from: 1.5, to: 4.5, steps: 7}
outputs: [Qsplit_DV_IUV, Q_DV_over_Q_UV, Vmax_DVin_cm_s, PIV_DVin, DPI_DVin, S_cm_s, D_cm_s, A_cm_s]
