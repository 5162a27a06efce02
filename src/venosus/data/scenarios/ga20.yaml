name: gestational age 20 weeks
description: The reference case scaled to 20 weeks (venosus.fetal.gestation documents the scaling).
gestational_age_weeks: 20
