"""A site TOML with `[[traffic]]` entries (several train types) through the
Python binding (issue 22, section 3): `assess_site` reads the train files
and speed logs by the same reader as `corrugation site --site`, so the
document is the command line's, number for number."""

from __future__ import annotations

import math
import os

import corrugation as cg

from conftest import ROOT


def test_assess_site_with_traffic_is_the_cli_site(cli, tmp_path):
    site = tmp_path / "traffic-site.toml"
    ex = ROOT / "examples"
    site.write_text(
        f'physical = "{ex / "track-60e1-physical.toml"}"\n'
        f'speeds_log = "{ex / "site/speeds.csv"}"\n'
        "[[traffic]]\n"
        f'train = "{ex / "train-bogie.toml"}"\n'
        "passes_per_day = 90\n"
        "[[traffic]]\n"
        f'train = "{ex / "site/train-trolley.toml"}"\n'
        "passes_per_day = 30\n"
        f'speeds_log = "{ex / "site/speeds-trolley.csv"}"\n'
    )
    doc = cli.json("site", "--site", str(site))
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        got = cg.assess_site(str(site))
    finally:
        os.chdir(cwd)
    assert got == doc
    assert [t["name"] for t in got["traffic"]] == [
        "two-axle bogie",
        "single-wheel trolley",
    ]
    assert got["passes_per_day"] == 120.0
    per_day = got["traffic_growth"]["log_growth_per_day"]
    assert math.isclose(
        per_day, 120.0 * math.log1p(got["observed"]["growth_rate"]), rel_tol=1e-9
    )
    shares = sum(t["share_of_peak_growth"] for t in got["traffic"])
    assert math.isclose(shares, 1.0, rel_tol=1e-12)
