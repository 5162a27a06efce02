name: gestational age 32 weeks
description: The reference case scaled to 32 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 32
