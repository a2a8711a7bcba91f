"""Trains (docs/formats.md, "Train file"; docs/model.md, "The pass of a
train"): ``corrugation.Train`` and the ``train=`` keyword of ``response``,
``growth``, ``sweep`` and ``optimize`` on a PhysicalModel with a track,
against the command line's ``--train`` on the same inputs (bit for bit),
a one-wheel train against the wheel (the same quantity by the coupled
solve), and the refusals (ValueError naming the field)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import corrugation as cg

from conftest import ROOT
from test_track_growth import same, same_sweep

PHYSICAL = ROOT / "examples/track-60e1-physical.toml"
BOGIE = ROOT / "examples/train-bogie.toml"
CAR = ROOT / "examples/train-metro-car.toml"


@pytest.fixture(scope="module")
def track() -> cg.PhysicalModel:
    return cg.PhysicalModel.load(PHYSICAL)


def test_train_reads_both_forms():
    bogie = cg.Train.load(BOGIE)
    assert bogie.offsets == [0.0, 2.5] and len(bogie) == 2 and bogie.name == "two-axle bogie"
    car = cg.Train.load(CAR)
    assert car.offsets == [0.0, 2.5, 12.6, 15.1]
    assert pickle.loads(pickle.dumps(car)) == car


@pytest.mark.parametrize("text, needle", [
    ("[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = 0.0\n", "wheel[2].offset = 0: two wheels at one place"),
    ("[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = 2500.0\n", "mm typed for m"),
    ("name = \"x\"\n", "no wheel"),
])
def test_bad_trains_are_refused_naming_the_field(text, needle):
    with pytest.raises(ValueError, match=None) as e:
        cg.Train.from_toml(text)
    assert needle in str(e.value)


def test_growth_sweep_response_optimize_are_the_cli_ones(cli, track):
    bogie = cg.Train.load(BOGIE)
    band = ["--fmin", "600", "--fmax", "1500"]
    doc = cli.json("growth", "--physical", PHYSICAL, "--train", BOGIE, "--dist", "normal",
                   "--std", "0.05", *band)
    g = cg.growth(track, "normal", std=0.05, fmin=600.0, fmax=1500.0, train=bogie)
    same(g, doc)
    assert g["wheels"] == 2 and g["model"]["train"]["offsets_m"] == [0.0, 2.5]
    doc = cli.json("sweep", "--physical", PHYSICAL, "--train", BOGIE, "--dist", "uniform",
                   "--std-max", "0.05", "--points", "3", *band)
    same_sweep(cg.sweep(track, "uniform", std_max=0.05, points=3, fmin=600.0, fmax=1500.0,
                        train=bogie), doc)
    doc = cli.json("response", "--physical", PHYSICAL, "--train", BOGIE, "--points", "5",
                   "--fmin", "600", "--fmax", "1500", "--speed-ratio", "1.1")
    r = cg.response(track, np.array(doc["frequency_hz"]), 1.1, train=bogie)
    assert list(r) == doc["log_gain"]
    doc = cli.json("optimize", "--physical", PHYSICAL, "--train", BOGIE, "--min-ratio", "0.9",
                   "--max-ratio", "1.1", *band)
    same(cg.optimize(track, 0.9, 1.1, fmin=600.0, fmax=1500.0, train=bogie), doc)


def test_a_one_wheel_train_is_the_wheel(track):
    one = cg.Train.from_toml("[[wheel]]\noffset = 0.0\n")
    f = np.linspace(100.0, 2000.0, 9)
    a, b = cg.response(track, f, 0.95), cg.response(track, f, 0.95, train=one)
    assert np.allclose(a, b, rtol=1e-12, atol=0.0)
    wheel = cg.growth(track, "normal", std=0.03, fmin=200.0, fmax=400.0)
    train = cg.growth(track, "normal", std=0.03, fmin=200.0, fmax=400.0, train=one)
    tol = 2.0 * (wheel["error_estimate"] + train["error_estimate"])
    assert abs(wheel["log_gain_peak"] - train["log_gain_peak"]) <= tol
    assert train["growth_rate_per_wheel"] == train["growth_rate"]


def test_a_train_needs_a_track(table1):
    bogie = cg.Train.load(BOGIE)
    with pytest.raises(ValueError, match="transfer receptance"):
        cg.growth(table1, "normal", std=0.05, train=bogie)
    with pytest.raises(TypeError, match="corrugation.Train"):
        cg.growth(cg.PhysicalModel.load(PHYSICAL), "normal", std=0.05, train=str(BOGIE))


def _rigid_wheel_csv(mass: float) -> str:
    """A rigid wheel's receptance -1 / (m w^2) tabulated at 40 frequencies,
    5 Hz to 10 kHz."""
    rows = ["frequency_hz,real,imag"]
    for j in range(40):
        f = 5.0 * 2000.0 ** (j / 39.0)
        w = 2.0 * np.pi * f
        rows.append(f"{f:e},{-1.0 / (mass * w * w):e},0")
    return "\n".join(rows) + "\n"


def test_a_wheel_with_its_own_measured_receptance(cli, track, tmp_path):
    """``wheel_receptance`` in the train file: read relative to the file by
    ``Train.load`` (or given by ``from_toml(..., wheel_receptances=...)``),
    kept through pickling, and the growth the command line's bit for bit;
    the table of the 350 kg rigid wheel gives the rigid bogie's G_r to
    1e-8."""
    (tmp_path / "w.csv").write_text(_rigid_wheel_csv(350.0))
    text = "[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = 2.5\nwheel_receptance = \"w.csv\"\n"
    path = tmp_path / "m.toml"
    path.write_text(text)
    loaded = cg.Train.load(path)
    given = cg.Train.from_toml(text, wheel_receptances={"w.csv": _rigid_wheel_csv(350.0)})
    assert loaded == given
    assert pickle.loads(pickle.dumps(loaded)) == loaded
    band = ["--fmin", "600", "--fmax", "1500"]
    doc = cli.json("growth", "--physical", PHYSICAL, "--train", path, "--dist", "constant", *band)
    g = cg.growth(track, "constant", fmin=600.0, fmax=1500.0, train=loaded)
    same(g, doc)
    assert g["model"]["train"]["wheel_receptance"] == [None, "w.csv"]
    rigid = cg.growth(track, "constant", fmin=600.0, fmax=1500.0, train=cg.Train.load(BOGIE))
    assert abs(g["growth_rate"] / rigid["growth_rate"] - 1.0) < 1e-8
    with pytest.raises(FileNotFoundError):
        cg.Train.from_toml(text)
