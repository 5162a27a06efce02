name: gestational age 40 weeks
description: The reference case scaled to 40 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 40
parameters: {thesis_case: 0}   # not a case of thesis Table 8.4
