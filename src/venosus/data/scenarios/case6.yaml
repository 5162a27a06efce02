name: narrow DV outlet (Table 8.4 case 6)
description: DV outlet diameter 1.6 mm, i.e. no DV taper.
parameters: {D_DVout_mm: 1.6, thesis_case: 6}
