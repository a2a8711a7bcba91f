"""Growth on a real track (PhysicalModel: a physical file with a [track])
and the fitted model (fit_model) against the command line on the same
inputs: `growth`, `sweep`, `response`, `optimize --physical` and `model
--physical` print every double in its shortest round-tripping form, so the
numbers must agree bit for bit. Beside it: ln|A| on the track against a
direct evaluation from the track's receptance (a second method), the
fitted model against the track within its fit error, bad inputs
(ValueError naming the keyword) and the GIL released."""

from __future__ import annotations

import pickle
import struct
import threading
import time
import warnings

import numpy as np
import pytest

import corrugation as cg

from conftest import ROOT, floats_of

PHYSICAL = ROOT / "examples/track-60e1-physical.toml"
TRACK = ROOT / "examples/track-60e1-discrete.toml"  # the same [track] table
SPEEDS = ROOT / "examples/site/speeds.csv"


def bits(x: float) -> bytes:
    return struct.pack("<d", x)


def same(py, doc) -> None:
    """The same document: keys, values, every float bit for bit."""
    assert py == doc
    assert [bits(x) for x in floats_of(py)] == [bits(x) for x in floats_of(doc)]


def same_sweep(s, doc) -> None:
    """A sweep's document: its arrays against the CLI's lists (null = NaN),
    every float bit for bit, and the same keys."""
    for key, value in doc.items():
        if isinstance(s[key], np.ndarray):
            want = [np.nan if v is None else v for v in value]
            assert [bits(x) for x in s[key]] == [bits(x) for x in want], key
        else:
            same(s[key], value)
    assert set(s) == set(doc)


@pytest.fixture(scope="module")
def track() -> cg.PhysicalModel:
    return cg.PhysicalModel.load(PHYSICAL)


@pytest.fixture(scope="module")
def fitted(track) -> cg.Model:
    return cg.fit_model(track, 20.0, 3000.0)


def test_physical_model_reads_the_file(track):
    assert track.support == "discrete" and track.contact_position == "midspan"
    assert track.contact_filter == "hertz" and track.unused_keys == []
    assert track.mean_speed == 22.22 and track.wear_acceleration == 1.0
    # k_c and the semi-axis of Table 1's contact (docs/model.md)
    assert abs(track.contact_stiffness / 1.25432e9 - 1) < 5e-6
    assert abs(track.contact_semi_axis * 1e3 - 6.2354) < 5e-5
    again = pickle.loads(pickle.dumps(track))
    assert again == track and repr(again) == repr(track)


@pytest.mark.parametrize("flags,kw", [
    (("--dist", "normal", "--std", "0.05"), {"dist": "normal", "std": 0.05}),
    (("--dist", "uniform", "--width95", "0.1", "--contact-filter", "none", "--fmin", "100",
      "--fmax", "2000"),
     {"dist": "uniform", "width95": 0.1, "contact_filter": "none", "fmin": 100.0,
      "fmax": 2000.0}),
    (("--dist", "empirical", "--speeds-log", SPEEDS, "--speed-unit", "kmh"),
     {"dist": "empirical", "speeds_log": SPEEDS, "speed_unit": "kmh"}),
])
def test_growth_on_a_track_is_the_cli_growth(cli, track, flags, kw):
    doc = cli.json("growth", "--physical", PHYSICAL, "--format", "json", *flags)
    with warnings.catch_warnings():
        # the empirical log's mean speed differs from the file's (as the
        # command line warns too)
        warnings.simplefilter("ignore")
        g = cg.growth(track, **kw)
    same(g, doc)
    assert g["model"]["kind"] == "receptance"


def test_sweep_on_a_track_is_the_cli_sweep(cli, track):
    doc = cli.json("sweep", "--physical", PHYSICAL, "--dist", "normal", "--std-max", "0.1",
                   "--points", "3", "--format", "json")
    s = cg.sweep(track, "normal", std_max=0.1, points=3)
    same_sweep(s, doc)


def test_response_on_a_track_is_the_cli_response(cli, track):
    doc = cli.json("response", "--physical", PHYSICAL, "--fmin", "50", "--fmax", "2500",
                   "--points", "60", "--speed-ratio", "1.05", "--format", "json")
    g = cg.response(track, doc["frequency_hz"], speed_ratio=1.05)
    assert [bits(x) for x in g] == [bits(x) for x in doc["log_gain"]]
    assert cg.response(track, doc["frequency_hz"][3], 1.05) == g[3]


def hertz(u):
    """H = 3 (sin u - u cos u) / u^3 (docs/model.md, the contact filter)."""
    return 3.0 * (np.sin(u) - u * np.cos(u)) / u**3


def direct_log_gain(track, f, a, filt):
    """ln|1 + K_b H(k)^2 / (1 + k_c (G_w + G_r)(i a w))| from the track's
    receptance (cg.receptance) and a rigid 350 kg wheel, G_w = -1/(m w^2)."""
    w = 2 * np.pi * f * a
    g = cg.receptance(cg.Track.load(TRACK), f * a, position="midspan") - 1.0 / (350.0 * w**2)
    h2 = hertz(2 * np.pi * f / track.mean_speed * track.contact_semi_axis) ** 2 if filt else 1.0
    z = track.wear_gain * h2 / (1.0 + track.contact_stiffness * g)
    return 0.5 * np.log1p(2.0 * z.real + np.abs(z) ** 2)  # ln|1 + z|, z ~ 1e-7


@pytest.mark.parametrize("filt", ["hertz", "none"])
def test_response_on_a_track_is_a_on_the_receptances(track, filt):
    f = np.geomspace(30.0, 2500.0, 200)
    got = cg.response(track, f, 0.95, contact_filter=filt)
    want = direct_log_gain(track, f, 0.95, filt == "hertz")
    # the two evaluations round differently: 1e-9 of the peak
    assert np.max(np.abs(got - want)) <= 1e-9 * np.max(np.abs(want))


def test_optimize_on_a_track_is_the_cli_optimize(cli, track):
    doc = cli.json("optimize", "--physical", PHYSICAL, "--min-ratio", "0.9", "--max-ratio",
                   "1.1", "--fmin", "100", "--fmax", "1500")
    same(cg.optimize(track, 0.9, 1.1, fmin=100.0, fmax=1500.0), doc)


def cli_fitted_toml(cli, *flags):
    text = cli.run("model", "--physical", PHYSICAL, "--format", "toml", *flags).stdout
    return "".join(line + "\n" for line in text.splitlines() if not line.startswith("#"))


def test_fit_is_the_cli_fit(cli, fitted):
    assert fitted.to_toml() == cli_fitted_toml(cli)
    doc = cli.json("model", "--physical", PHYSICAL, "--format", "json")
    del doc["fit_seconds"]
    same(fitted.to_dict(), doc)
    assert fitted.is_fitted and fitted.modes == []
    assert fitted.fit_band_hz == (20.0, 3000.0)
    assert 0 < fitted.fit_error <= 1e-3
    assert fitted.sections == doc["sections"] and fitted.contact_filter == "hertz"
    # D(0) = 1 exactly (A(0) = 1): the fit's constraint
    assert abs(fitted.to_dict()["static_force_fraction"] - 1.0) < 1e-12


def test_fit_options_are_the_cli_flags(cli, track):
    m = cg.fit_model(track, fmin=50.0, fmax=2000.0, max_order=30, tolerance=3e-3, points=300)
    assert m.to_toml() == cli_fitted_toml(cli, "--fmin", "50", "--fmax", "2000",
                                          "--max-order", "30", "--tolerance", "3e-3",
                                          "--points", "300")
    assert m.fit_error <= 3e-3 and m.fit_band_hz == (50.0, 2000.0)
    # a path works as the model's file
    assert cg.fit_model(PHYSICAL, 50.0, 2000.0, 30, 3e-3, 300) == m


def test_fitted_model_round_trips(fitted):
    again = pickle.loads(pickle.dumps(fitted))
    assert again == fitted and again.to_toml() == fitted.to_toml()
    assert [bits(x) for x in floats_of(again.sections)] == \
        [bits(x) for x in floats_of(fitted.sections)]
    assert cg.Model.from_toml(fitted.to_toml()) == fitted


def test_fitted_response_is_the_track_within_the_fit_error(track, fitted):
    # A_fit - A = -K_b H^2 (D_fit - D), |D_fit - D| <= e max|1 - D| over the band;
    # max|1 - D| from the direct receptance on the fit's own sample grid.
    f = np.geomspace(25.0, 2800.0, 400)
    a = 1.0
    got = cg.response(fitted, f, a)
    want = cg.response(track, f, a)
    w = 2 * np.pi * np.geomspace(20.0, 3000.0, 400)
    g = cg.receptance(cg.Track.load(TRACK), w / (2 * np.pi), position="midspan") \
        - 1.0 / (350.0 * w**2)
    one_minus_d = np.max(np.abs(1.0 / (1.0 + track.contact_stiffness * g)))
    bound = track.wear_gain * fitted.fit_error * one_minus_d * 1.01  # 1 %: between samples
    assert np.max(np.abs(got - want)) <= bound
    # and the fit is not trivially close: the growth itself is far larger
    assert np.max(np.abs(want)) > 20 * bound


def test_fitted_response_refuses_outside_its_band(fitted):
    with pytest.raises(ValueError, match=r"frequency_hz: .*fit_band_hz = \[20, 3000\] Hz"):
        cg.response(fitted, [100.0, 2900.0], speed_ratio=1.1)


@pytest.fixture(scope="module")
def fitted_toml(fitted, tmp_path_factory):
    path = tmp_path_factory.mktemp("fit") / "track-fit.toml"
    path.write_text(fitted.to_toml())
    return path


def test_growth_and_sweep_on_the_fitted_model_are_the_cli_ones(cli, fitted, fitted_toml):
    doc = cli.json("growth", "--model", fitted_toml, "--dist", "normal", "--std", "0.05",
                   "--format", "json")
    same(cg.growth(fitted, "normal", std=0.05), doc)
    assert doc["model"]["form"] == "fitted"
    doc = cli.json("sweep", "--model", fitted_toml, "--dist", "normal", "--std-max", "0.05",
                   "--points", "3", "--format", "json")
    s = cg.sweep(fitted, "normal", std_max=0.05, points=3)
    same_sweep(s, doc)


def read_profile_csv(path):
    lines = path.read_text().splitlines()
    assert lines[0] == "x,z", lines[0]
    xz = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    return xz[:, 0], xz[:, 1]


def test_simulate_on_the_fitted_model_is_the_cli_simulation(cli, fitted, fitted_toml, tmp_path):
    # A grid of 5 mm over 0.9 m keeps every wavelength it carries inside the
    # fit's band at speed ratios 0.95-1.05 (docs/model.md, the band rule).
    dx, n = 5e-3, 180
    x = np.arange(n) * dx
    z0 = 1e-6 * np.sin(2 * np.pi * x / 0.05)
    prof = tmp_path / "z0.csv"
    prof.write_text("x,z\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(x, z0)))
    speeds = [0.95, 1.0, 1.05]
    sf = tmp_path / "speeds.txt"
    sf.write_text("".join(f"{s!r}\n" for s in speeds))
    out = tmp_path / "out.csv"
    cli.run("simulate", "--model", fitted_toml, "--profile-csv", prof, "--speeds-file", sf,
            "--out", out)
    _, z_cli = read_profile_csv(out)
    got = cg.simulate(fitted, z0, dx, speeds)
    assert [bits(v) for v in got] == [bits(v) for v in z_cli]
    assert np.max(np.abs(got - z0)) > 0


def test_time_domain_on_the_fitted_model_keeps_to_its_band(fitted):
    # 0.2 mm carries 2.4 mm waves: 10 kHz at the mean speed, above the band.
    with pytest.raises(ValueError, match=r"fit_band_hz = \[20, 3000\] Hz"):
        cg.simulate(fitted, np.zeros(100), 2e-4, [1.0])
    # The residues need a rational A: the model's Hertz filter is not.
    with pytest.raises(ValueError, match="not rational"):
        cg.analytic(fitted, "sine", [1.0], [0.1], wavelength=0.05)


def test_optimize_on_the_fitted_model_is_the_cli_optimize(cli, fitted, fitted_toml):
    doc = cli.json("optimize", "--model", fitted_toml, "--min-ratio", "0.9", "--max-ratio",
                   "1.1", "--format", "json")
    same(cg.optimize(fitted, 0.9, 1.1), doc)


def test_fit_missing_its_tolerance_says_so(track):
    with pytest.raises(ValueError) as e:
        cg.fit_model(track, max_order=2, tolerance=1e-6)
    msg = str(e.value)
    assert "fit_model: the fit of D(s) over 20 to 3000 Hz" in msg
    assert "order" in msg and "1e-6" in msg.replace("0.000001", "1e-6"), msg


@pytest.mark.parametrize("call,fragment", [
    (lambda t: cg.growth(t, "normal", std=0.05, contact_filter="gauss"), "contact_filter = 'gauss'"),
    (lambda t: cg.growth(t, "normal", std=0.05, fmin=-1.0), "fmin = -1"),
    (lambda t: cg.growth(t, "normal", std=0.05, fmin=500.0, fmax=400.0), "fmax = 400"),
    (lambda t: cg.growth(t, "normal", std=0.05, damping_scale=2.0), "damping_scale apply"),
    (lambda t: cg.growth(t, "normal"), "std"),
    (lambda t: cg.sweep(t, "normal", std_max=0.1, independent_modes=True),
     "independent_modes apply"),
    (lambda t: cg.sweep(t, "constant", std_max=0.1), 'dist = "constant"'),
    (lambda t: cg.sweep(t, "normal", std_max=0.1, points=1), "points 1 with std_max"),
    (lambda t: cg.response(t, [100.0], speed_ratio=0.0), "speed_ratio = 0"),
    (lambda t: cg.optimize(t, 0.9, 0.95), "max_ratio"),
    (lambda t: cg.fit_model(t, fmin=0.0), "fmin = 0"),
    (lambda t: cg.fit_model(t, points=1), "points"),
    (lambda t: cg.fit_model(t, tolerance=-1.0), "tolerance"),
    (lambda t: cg.fit_model(t, max_order=0), "max_order"),
])
def test_bad_inputs_name_the_keyword(track, call, fragment):
    with pytest.raises(ValueError, match=fragment.replace("(", r"\(").replace("[", r"\[")):
        call(track)


def test_track_keywords_are_refused_on_a_modal_model(table1):
    with pytest.raises(ValueError, match="contact_filter apply to a PhysicalModel"):
        cg.growth(table1, "normal", std=0.05, contact_filter="none")
    with pytest.raises(ValueError, match="fmin, fmax apply to a PhysicalModel"):
        cg.sweep(table1, "normal", std_max=0.1, fmin=20.0, fmax=100.0)
    with pytest.raises(ValueError, match="contact_filter apply"):
        cg.response(table1, [100.0], contact_filter="hertz")


def test_a_file_without_a_track_is_refused():
    with pytest.raises(ValueError, match=r"no \[track\] table .*Model.from_physical"):
        cg.PhysicalModel.load(ROOT / "examples/table1-physical.toml")
    with pytest.raises(FileNotFoundError):
        cg.PhysicalModel.load(ROOT / "examples/no-such-track.toml")


@pytest.mark.parametrize("call", [
    lambda t: cg.fit_model(t),
    lambda t: cg.sweep(t, "normal", std_max=0.1, points=5),
])
def test_gil_is_released_during_the_long_calls(track, call):
    started, done = threading.Event(), threading.Event()

    def work():
        started.set()
        call(track)
        done.set()

    th = threading.Thread(target=work)
    th.start()
    started.wait()
    ticks = 0
    while not done.is_set():
        ticks += 1  # Python code runs here only while the GIL is free
        time.sleep(0.001)
    th.join()
    assert ticks >= 5
