name: gestational age 28 weeks
description: The reference case scaled to 28 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 28
parameters: {thesis_case: 0}   # not a case of thesis Table 8.4
