name: gestational age 24 weeks
description: The reference case scaled to 24 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 24
parameters: {thesis_case: 0}   # not a case of thesis Table 8.4
