#!/usr/bin/env python3
"""Generates a SYNTHETIC railway network of sites for the network example.

Nothing here is measured: every site is made up from seeded random draws,
for the example and the tests only. A site is a curve or a straight with
its own traffic: a modal model (the preset ``table1`` with its mean speed,
its wear gain and its damping varied), a speed log (a mix of fast and slow
services about the line speed), a rail roughness profile (a random-phase
background spectrum plus a corrugation of a few micrometres) and a limit
on the peak-to-peak depth of the 10-100 mm band; the optimal policy is
sought within +-5 % of the mean speed.

    python examples/network/generate.py --sites 200 --out out/network/sites

writes ``site-000/site.toml`` ... (each with ``model.toml``,
``speeds.csv``, ``profile.csv``) and ``sites.txt``, the list of the site
TOMLs. Deterministic: the same ``--sites`` and ``--seed`` give the same
files.
"""

from __future__ import annotations

import argparse
import math
import os
import random
from typing import Any, Dict, List

import numpy as np

import corrugation as cg

SYNTHETIC = "# SYNTHETIC (made-up data for the network example, not measured)\n"


def model_toml(m: Dict[str, Any]) -> str:
    """The modal-model TOML of a model dict (``Model.to_dict``'s keys);
    numbers as ``repr``, which reads back to the same double."""
    lines = [SYNTHETIC]
    if m.get("name"):
        lines.append(f'name = "{m["name"]}"\n')
    for key in ("mean_speed", "contact_stiffness", "wear_gain", "wear_acceleration"):
        if key in m:
            lines.append(f"{key} = {m[key]!r}\n")
    for mode in m["modes"]:
        lines.append("\n[[mode]]\n")
        for key in ("frequency_hz", "damping_ratio", "modal_mass", "wheel_participation"):
            lines.append(f"{key} = {mode[key]!r}\n")
    return "".join(lines)


def site_model(rng: random.Random, base: cg.Model, k: int) -> Dict[str, Any]:
    """The preset's model with its damping scaled (1-2), its wear
    gain (0.6-1.5 times) and its line speed (60-140 km/h) varied."""
    m = base.with_damping_scale(rng.uniform(1.0, 2.0)).to_dict()
    m["name"] = f"synthetic site {k:03d}"
    m["mean_speed"] = round(rng.uniform(60.0, 140.0) / 3.6, 3)
    m["wear_gain"] = m["wear_gain"] * rng.uniform(0.6, 1.5)
    return m


def speed_log(rng: random.Random, line_speed_kmh: float) -> str:
    """A log of 200-400 passes: fast services about the line speed (spread
    1-6 %) and a share (0-30 %) of slower services (80-95 % of it)."""
    n = rng.randint(200, 400)
    spread = rng.uniform(0.01, 0.06)
    slow_share = rng.uniform(0.0, 0.3)
    slow = rng.uniform(0.80, 0.95)
    rows = [SYNTHETIC, "pass,speed_kmh\n"]
    for k in range(n):
        centre = line_speed_kmh * (slow if rng.random() < slow_share else 1.0)
        v = max(5.0, rng.gauss(centre, spread * line_speed_kmh))
        rows.append(f"{k + 1},{v:.1f}\n")
    return "".join(rows)


def roughness(rng: random.Random, wavelength_m: float) -> str:
    """2 m of profile at 1 mm (x in m, z in um): a background of level
    L(lambda) = 15 log10(lambda / 0.1 m) + offset dB re 1 um (offset -6 to
    +3 dB) in random phases, plus a corrugation of 0.5-3 um rms at
    ``wavelength_m``."""
    n, dx = 2000, 1e-3
    length = n * dx
    offset = rng.uniform(-6.0, 3.0)
    lines = []
    for k in range(4, n // 2):
        lam = length / k
        band_ms = 10 ** ((15 * math.log10(lam / 0.1) + offset) / 10)
        per_band = max(1.0, (length / lam) * (10**0.05 - 10**-0.05))
        amp = math.sqrt(2 * band_ms / per_band * rng.expovariate(1.0))
        lines.append((k, amp, rng.uniform(0, 2 * math.pi)))
    kc = max(1, round(length / wavelength_m))
    rms = rng.uniform(0.5, 3.0)
    # The sum over the lines at every point at once (numpy: a 2000 x 996
    # table of cosines, about 50 ms; the same sum as term by term to
    # rounding, far below the 1e-4 um written).
    k, a, p = (np.array(c) for c in zip(*lines))
    x = np.arange(n) * dx
    z = np.cos(2 * math.pi * np.outer(x, k) / length + p) @ a
    z += rms * math.sqrt(2) * np.sin(2 * math.pi * kc * x / length)
    rows = [SYNTHETIC, "x_m,z_um\n"]
    rows.extend(f"{xj:.3f},{zj:.4f}\n" for xj, zj in zip(x.tolist(), z.tolist()))
    return "".join(rows)


def write_site(folder: str, k: int, rng: random.Random, base: cg.Model) -> str:
    os.makedirs(folder, exist_ok=True)
    m = site_model(rng, base, k)
    line_kmh = m["mean_speed"] * 3.6
    files = {
        "model.toml": model_toml(m),
        "speeds.csv": speed_log(rng, line_kmh),
        # The corrugation near the wavelength of the contact resonance.
        "profile.csv": roughness(rng, m["mean_speed"] / rng.uniform(260.0, 340.0)),
        "site.toml": (
            SYNTHETIC
            + 'model = "model.toml"\n'
            + 'speeds_log = "speeds.csv"\n'
            + 'speed_unit = "kmh"\n'
            + 'roughness = "profile.csv"\n'
            + f"passes_per_day = {rng.choice([300, 600, 1200, 2400, 4800])}\n"
            + f"limit_depth_mm = {rng.choice([0.03, 0.05, 0.08, 0.1])}\n"
            + "depth_band_mm = [10.0, 100.0]\n"
            # The speed band the operator can hold: the optimal policy's limits.
            + "min_ratio = 0.95\n"
            + "max_ratio = 1.05\n"
        ),
    }
    for name, text in files.items():
        with open(os.path.join(folder, name), "w") as f:
            f.write(text)
    return os.path.join(folder, "site.toml")


def generate(sites: int, out: str, seed: int = 2026) -> List[str]:
    """Writes ``sites`` synthetic sites under ``out``; returns the paths of
    their site TOMLs (also listed in ``out/sites.txt``)."""
    base = cg.Model.preset("table1")
    paths = []
    for k in range(sites):
        rng = random.Random(seed * 100003 + k)
        paths.append(write_site(os.path.join(out, f"site-{k:03d}"), k, rng, base))
    with open(os.path.join(out, "sites.txt"), "w") as f:
        f.write("".join(p + "\n" for p in paths))
    return paths


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sites", type=int, default=200, help="number of sites (default 200)")
    p.add_argument("--out", default="out/network/sites", help="folder to write the sites to")
    p.add_argument("--seed", type=int, default=2026, help="random seed (default 2026)")
    a = p.parse_args()
    paths = generate(a.sites, a.out, a.seed)
    print(f"{len(paths)} synthetic sites in {a.out} (list: {os.path.join(a.out, 'sites.txt')})")


if __name__ == "__main__":
    main()
