#!/usr/bin/env python3
"""Generates the SYNTHETIC example site (speeds.csv, profile.csv).

Nothing here is measured: the speeds are drawn from a made-up mix of
passenger and slower services, and the profile is a random-phase sum of
sinusoids with a smooth, made-up roughness spectrum plus a small 70 mm
corrugation. Deterministic (fixed seeds); rerun to regenerate exactly.
"""
import math
import random

HERE = __file__.rsplit("/", 1)[0] if "/" in __file__ else "."

# Speeds: 400 wheel-set passes; 85 % around 81 km/h, 15 % around 72 km/h.
rng = random.Random(20261212)
with open(f"{HERE}/speeds.csv", "w") as f:
    f.write("# SYNTHETIC example speed log (not measured data): one row per pass\n")
    f.write("pass,time,speed_kmh\n")
    for k in range(400):
        if rng.random() < 0.85:
            v = rng.gauss(81.0, 2.5)
        else:
            v = rng.gauss(72.0, 2.0)
        minute = 5 * 60 + k * 2
        f.write(f"{k + 1},{minute // 60:02d}:{minute % 60:02d},{v:.1f}\n")

# Profile: 8 m at 1 mm. Background band level L(lambda) = 15 log10(lambda / 0.1 m)
# dB re 1 um spread over the lines of each band with exponential (chi-square 2)
# line powers and random phases; plus a 70 mm sinusoid of 2 um rms.
rng = random.Random(7)
n, dx = 8000, 1e-3
length = n * dx
lines = []
for k in range(4, n // 2):  # lambda from 2 m down to 2 mm
    lam = length / k
    band_ms = 10 ** (15 * math.log10(lam / 0.1) / 10)  # um^2 per band
    lines_per_band = max(1.0, (length / lam) * (10 ** 0.05 - 10 ** -0.05))
    ms = band_ms / lines_per_band * rng.expovariate(1.0)
    lines.append((k, math.sqrt(2 * ms), rng.uniform(0, 2 * math.pi)))
k70 = round(length / 0.070)
lines.append((k70, 2.0 * math.sqrt(2.0), 0.3))
with open(f"{HERE}/profile.csv", "w") as f:
    f.write("# SYNTHETIC example rail roughness profile (not measured data)\n")
    f.write("x_m,z_um\n")
    for j in range(n):
        x = j * dx
        z = sum(a * math.cos(2 * math.pi * k * x / length + p) for k, a, p in lines)
        f.write(f"{x:.3f},{z:.4f}\n")
