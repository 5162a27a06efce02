name: gestational age 40 weeks
description: The reference case scaled to 40 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 40
