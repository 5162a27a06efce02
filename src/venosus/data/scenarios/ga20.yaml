name: gestational age 20 weeks
description: The reference case scaled to 20 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 20
parameters: {thesis_case: 0}   # not a case of thesis Table 8.4
