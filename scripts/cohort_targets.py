#!/usr/bin/env python3
"""Writes the example cohort: models/targets/cohort/sNN.csv and models/cohort/jobs.csv.

Each subject's measured forces are the Garner & Shim male means
(models/targets/garner_shim_male.csv) times the subject's strength factor, drawn uniformly in
[0.8, 1.2], times 1 + 0.10·z per exercise, z standard normal (Box-Muller): a 10 % SD of
exercise-to-exercise noise. The target angles are the means'. Seed 2026; the draws use only
random.random(), whose sequence for a seed is fixed across Python 3 versions.

Run from the project root: python3 scripts/cohort_targets.py
"""

import csv
import math
import random
from pathlib import Path

SEED = 2026
SUBJECTS = 8
NOISE_SD = 0.10
STRENGTH = (0.8, 1.2)

root = Path(__file__).resolve().parent.parent
means = list(csv.DictReader(open(root / "models/targets/garner_shim_male.csv")))
rng = random.Random(SEED)


def normal():
    u1, u2 = rng.random(), rng.random()
    return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)


targets = root / "models/targets/cohort"
targets.mkdir(parents=True, exist_ok=True)
(root / "models/cohort").mkdir(exist_ok=True)
jobs = ["subject,model,targets,seed"]
for n in range(1, SUBJECTS + 1):
    subject = f"s{n:02d}"
    strength = STRENGTH[0] + (STRENGTH[1] - STRENGTH[0]) * rng.random()
    rows = ["exercise,protocol,force_n,elevation_rad,protraction_rad"]
    for m in means:
        force = float(m["force_n"]) * strength * (1.0 + NOISE_SD * normal())
        rows.append(
            f"{m['exercise']},{m['protocol']},{force:.1f},{m['elevation_rad']},{m['protraction_rad']}"
        )
    (targets / f"{subject}.csv").write_text("\n".join(rows) + "\n")
    jobs.append(f"{subject},../shoulder_girdle.xml,../targets/cohort/{subject}.csv,{n}")
(root / "models/cohort/jobs.csv").write_text("\n".join(jobs) + "\n")
