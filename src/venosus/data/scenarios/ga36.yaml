name: gestational age 36 weeks
description: The reference case scaled to 36 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 36
parameters: {thesis_case: 2}   # the reference case scaled to 36 weeks is Table 8.4 case 2
