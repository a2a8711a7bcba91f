"""The bindings state the library's requests (`ProfileRequest` for
`analytic`'s initial profile, `PolicyRequest` for `optimize`, the
simulation request's acceleration): their refusals name the keyword, and
read as the command line's with each flag written as its keyword; the
defaults are the command line's."""

from __future__ import annotations

import re

import numpy as np
import pytest

import corrugation as cg

from conftest import ROOT

SITE = ROOT / "examples/site"


def keywords(text: str) -> str:
    """The command line's message with each flag `--bump-length` written
    as the keyword `bump_length` (independent of the bindings' tables)."""
    return re.sub(r"--([a-z][a-z0-9-]*)", lambda m: m.group(1).replace("-", "_"), text)


def message(fn) -> str:
    with pytest.raises(ValueError) as info:
        fn()
    return str(info.value)


def speeds_file(tmp_path, speeds):
    sf = tmp_path / "speeds.txt"
    sf.write_text("".join(f"{s}\n" for s in speeds))
    return sf


def cli_message(cli, *args) -> str:
    r = cli.run(*args, check=False)
    assert r.returncode == 2, r.stderr
    return keywords(r.stderr)


@pytest.mark.parametrize("profile,given,flags", [
    ("step", dict(wavelength=0.1), ["--wavelength", "0.1"]),
    ("impulse", dict(bump_length=1e-3), ["--bump-length", "1e-3"]),
    ("sine", dict(position=0.01), ["--position", "0.01"]),
    ("bump", dict(wavelength=0.05), ["--wavelength", "0.05"]),
    ("sine", dict(wavelength=0.0), ["--wavelength", "0"]),
    ("bump", dict(bump_length=-1e-3), ["--bump-length", "-1e-3"]),
    ("step", dict(amplitude=float("inf")), ["--amplitude", "inf"]),
    ("bump", dict(position=float("nan")), ["--position", "NaN"]),
])
def test_analytic_profile_refusals_are_the_cli_ones(cli, table1, table1_toml, tmp_path, profile,
                                                    given, flags):
    msg = message(lambda: cg.analytic(table1, profile, [1.0], [0.1], **given))
    (keyword,) = given
    assert msg.startswith(keyword), msg
    assert "--" not in msg, msg
    sf = speeds_file(tmp_path, [1.0])
    want = cli_message(cli, "analytic", "--model", table1_toml, "--profile", profile, *flags,
                       "--x", "0.1", "--speeds-file", sf)
    assert msg in want, (msg, want)


def test_analytic_only_keywords_name_both_shapes(table1):
    msg = message(lambda: cg.analytic(table1, "step", [1.0], [0.1], wavelength=0.1))
    assert msg == "wavelength applies to profile sine only, not to profile step"
    msg = message(lambda: cg.analytic(table1, "sine", [1.0], [0.1], bump_length=1e-3))
    assert msg == "bump_length applies to profile bump only, not to profile sine"
    msg = message(lambda: cg.analytic(table1, "zigzag", [1.0], [0.1]))
    assert msg == 'profile = "zigzag": must be one of impulse, step, sine, bump'


@pytest.mark.parametrize("profile,explicit", [
    ("impulse", dict(amplitude=1.0)),
    ("step", dict(amplitude=1e-7)),
    ("sine", dict(amplitude=1e-9, wavelength=0.025)),
    ("bump", dict(amplitude=1e-6, bump_length=1e-3, position=0.0)),
])
def test_analytic_defaults_are_the_cli_defaults(cli, table1, table1_toml, tmp_path, profile,
                                                explicit):
    """No parameter given: the CLI's profile with no flags, bit for bit, and
    the profile with the documented defaults given explicitly."""
    x = [0.002, 0.05, 0.1]
    sf = speeds_file(tmp_path, [1.0, 1.02])
    doc = cli.json("analytic", "--model", table1_toml, "--profile", profile, "--speeds-file", sf,
                   "--x", ",".join(map(str, x)), "--format", "json")
    got = cg.analytic(table1, f" {profile.upper()} ", [1.0, 1.02], x, full_output=True)
    assert got["profile"] == profile == doc["profile"]
    assert got["z"].tolist() == doc["z"]
    again = cg.analytic(table1, profile, [1.0, 1.02], x, **explicit)
    assert again.tolist() == doc["z"]
    assert np.max(np.abs(again)) > 0


def test_optimize_band_refusals_are_the_cli_ones(cli, table1, table1_toml):
    """A one-ended band on a model is refused by the policy request, in the
    CLI's words; the limits are checked before the band."""
    model = SITE / "model.toml"
    m = cg.Model.load(model)
    for given, flags in [(dict(fmin=250.0), ["--fmin", "250"]),
                         (dict(fmax=350.0), ["--fmax", "350"]),
                         (dict(fmin=350.0, fmax=250.0), ["--fmin", "350", "--fmax", "250"])]:
        msg = message(lambda: cg.optimize(m, 0.95, 1.05, atoms=41, **given))
        assert msg.startswith(next(iter(given))), msg
        want = cli_message(cli, "optimize", "--model", model, "--min-ratio", "0.95",
                           "--max-ratio", "1.05", "--atoms", "41", *flags)
        assert msg in want, (msg, want)
    msg = message(lambda: cg.optimize(table1, 0.9, 0.95, fmin=250.0))
    assert msg.startswith("min_ratio = 0.9, max_ratio = 0.95"), msg


def test_optimize_with_a_band_is_the_cli_optimize(cli):
    model = SITE / "model.toml"
    doc = cli.json("optimize", "--model", model, "--min-ratio", "0.95", "--max-ratio", "1.05",
                   "--atoms", "41", "--fmin", "250", "--fmax", "350")
    got = cg.optimize(cg.Model.load(model), 0.95, 1.05, atoms=41, fmin=250.0, fmax=350.0)
    assert got == doc
    assert list(got) == list(doc)


@pytest.mark.parametrize("acceleration,shown", [
    (0.5, "0.5"), (0.0, "0"), (-3.0, "-3"), (float("nan"), "NaN"), (float("inf"), "inf"),
])
def test_simulate_acceleration_is_the_requests_refusal(table1, acceleration, shown):
    msg = message(lambda: cg.simulate(table1, np.zeros(50), 2e-4, [1.0],
                                      acceleration=acceleration))
    assert msg == f"acceleration = {shown}: must be a finite number >= 1"
