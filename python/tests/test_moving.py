"""The wheels rolling over the track's supports (docs/model.md, "The
moving wheel"): ``corrugation.simulate_moving`` against the command line's
``simulate --physical FILE --moving`` on the same inputs (bit for bit: one
wheel and the bogie, the linear and the Hertz contact, the causal damping
law), and the refusals (the keyword named)."""

from __future__ import annotations

import numpy as np
import pytest

import corrugation as cg

from conftest import ROOT
from test_api import bits, read_profile_csv

MOVING = ROOT / "examples/track-60e1-moving.toml"
BOGIE = ROOT / "examples/train-bogie.toml"
WAVELENGTH = 0.025
DX = 0.001


def cli_run(cli, tmp_path, physical, speeds, extra):
    """The command line's moving run over a sine of WAVELENGTH, 1.5 m at
    DX, through `speeds`: (its initial profile, its final one)."""
    sf = tmp_path / "speeds.txt"
    sf.write_text("".join(f"{float(s)!r}\n" for s in speeds))
    out = tmp_path / "out.csv"
    cli.run("simulate", "--physical", physical, "--moving", "--profile", "sine",
            "--wavelength", WAVELENGTH, "--amplitude", "1e-6", "--length", "1.5", "--dx", DX,
            "--speeds-file", sf, "--out", out, "--snapshots", "0", *extra)
    _, z0 = read_profile_csv(tmp_path / "out.pass0.csv")
    _, z = read_profile_csv(out)
    return z0, z


@pytest.mark.parametrize("train,contact", [(None, "linear"), (BOGIE, "linear"),
                                           (None, "hertz")])
def test_simulate_moving_is_the_cli_moving_run(cli, tmp_path, train, contact):
    speeds = [1.0, 0.95, 1.08]
    extra = ["--contact", contact] + ([] if train is None else ["--train", train])
    z0, z_cli = cli_run(cli, tmp_path, MOVING, speeds, extra)
    pm = cg.PhysicalModel.load(MOVING)
    t = None if train is None else cg.Train.load(train)
    got = cg.simulate_moving(pm, z0, DX, speeds, train=t, contact=contact,
                             wavelengths=(WAVELENGTH, WAVELENGTH))
    assert got.dtype == np.float64 and got.shape == z0.shape
    assert [bits(v) for v in got] == [bits(v) for v in z_cli]
    assert np.max(np.abs(got - z0)) > 0  # the passes changed the profile


def test_simulate_moving_on_a_causal_track_is_the_cli_run(cli, tmp_path):
    text = MOVING.read_text().replace('[track]\n', '[track]\ndamping = "causal"\n', 1)
    causal = tmp_path / "causal.toml"
    causal.write_text(text)
    speeds = [1.0, 1.04]
    z0, z_cli = cli_run(cli, tmp_path, causal, speeds, [])
    pm = cg.PhysicalModel.load(causal)
    got = cg.simulate_moving(pm, z0, DX, speeds, wavelengths=(WAVELENGTH, WAVELENGTH))
    assert [bits(v) for v in got] == [bits(v) for v in z_cli]
    # Not the hysteretic track's answer: the damping law matters.
    hyst = cg.simulate_moving(cg.PhysicalModel.load(MOVING), z0, DX, speeds,
                              wavelengths=(WAVELENGTH, WAVELENGTH))
    assert np.max(np.abs(got - hyst)) > 1e-6 * np.max(np.abs(got - z0))


def test_simulate_moving_refusals_name_the_keyword(table1):
    pm = cg.PhysicalModel.load(MOVING)
    z0 = 1e-6 * np.sin(2 * np.pi * np.arange(1500) * DX / WAVELENGTH)
    band = (WAVELENGTH, WAVELENGTH)
    with pytest.raises(TypeError, match="PhysicalModel"):
        cg.simulate_moving(table1, z0, DX, [1.0], wavelengths=band)
    with pytest.raises(ValueError, match="contact"):
        cg.simulate_moving(pm, z0, DX, [1.0], contact="rigid", wavelengths=band)
    with pytest.raises(ValueError, match="wavelengths"):
        cg.simulate_moving(pm, z0, DX, [1.0], wavelengths=(0.0, 0.1))
    with pytest.raises(ValueError, match=r"speed_ratios\[1\]"):
        cg.simulate_moving(pm, z0, DX, [1.0, -1.0], wavelengths=band)
    with pytest.raises(ValueError, match="contact_filter"):
        cg.simulate_moving(pm, z0, DX, [1.0], contact_filter="gauss", wavelengths=band)
    # The default band, (2 dx, N dx), asks the ring for more than it resolves.
    with pytest.raises(ValueError, match="wavelengths"):
        cg.simulate_moving(pm, z0, DX, [1.0])
    head = MOVING.read_text().split("[track]")[0]
    text = head + '[track]\nsupport = "measured"\nmeasured = "track-measured-midspan.csv"\n'
    measured = cg.PhysicalModel.from_toml(text, base_dir=ROOT / "examples")
    with pytest.raises(ValueError, match=r"\[track\]"):
        cg.simulate_moving(measured, z0, DX, [1.0], wavelengths=band)
