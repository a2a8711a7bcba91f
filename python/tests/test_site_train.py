"""A site TOML with `train = ...` through the Python binding (issue 22,
section 3): `assess_site` reads the same keys as `corrugation site --site`,
so the document is the command line's, number for number."""

from __future__ import annotations

import os

import corrugation as cg

from conftest import ROOT


def test_assess_site_with_a_train_is_the_cli_site(cli, tmp_path):
    site = tmp_path / "bogie-site.toml"
    ex = ROOT / "examples"
    site.write_text(
        f'physical = "{ex / "track-60e1-physical.toml"}"\n'
        f'speeds_log = "{ex / "site/speeds.csv"}"\n'
        'passes_per_day = 100\n'
        f'train = "{ex / "train-bogie.toml"}"\n'
    )
    doc = cli.json("site", "--site", str(site))
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        got = cg.assess_site(str(site))
    finally:
        os.chdir(cwd)
    assert got == doc
    assert got["wheels"] == 2
    assert got["train"]["offsets_m"] == [0.0, 2.5]
    assert len(got["en13231_bands"]) == 4
