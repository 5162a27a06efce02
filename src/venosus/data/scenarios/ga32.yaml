name: gestational age 32 weeks
description: The reference case scaled to 32 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 32
parameters: {thesis_case: 0}   # not a case of thesis Table 8.4
