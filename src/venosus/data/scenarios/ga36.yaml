name: gestational age 36 weeks
description: The reference case scaled to 36 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 36
