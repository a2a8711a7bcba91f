"""Bad inputs raise ValueError (naming the Python keyword, never the
command-line flag), missing files FileNotFoundError; arrays of another
dtype are converted or refused, other shapes refused; the GIL is released
and Ctrl-C stops a long call."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import corrugation as cg

from conftest import ROOT

SITE = ROOT / "examples/site"


def refused(fn, *fragments, exc=ValueError):
    with pytest.raises(exc) as info:
        fn()
    msg = str(info.value)
    for f in fragments:
        assert f in msg, msg
    assert "--" not in msg, f"a flag instead of a keyword: {msg}"
    return msg


def test_bad_growth_inputs(table1):
    refused(lambda: cg.growth(table1, "normal", std=-1), "std", "-1")
    refused(lambda: cg.growth(table1, "bogus", std=0.1), "dist", "bogus")
    refused(lambda: cg.growth(table1, "normal"), "give std S or width95 W")
    refused(lambda: cg.growth(table1, "normal", std=0.1, width95=0.2), "std and width95")
    refused(lambda: cg.growth(table1, "normal", std=0.05, damping_scale=0), "damping_scale")
    refused(lambda: cg.growth(table1, "normal", std=0.05, damping_scale=1e-4),
            "damping_scale", "below 1e-6", "use a scale in")
    refused(lambda: cg.growth(table1, "uniform", lower=0.8, upper=1.1), "lower", "upper")
    refused(lambda: cg.growth(table1, "constant", std=0.1), "no spread")
    refused(lambda: cg.growth(table1, "truncated-normal", std=0.05), "lower")
    refused(lambda: cg.growth(table1, "empirical"), "speeds_log")
    refused(lambda: cg.growth(table1, "normal", std=0.05, speeds_log="x.csv"), "empirical")
    refused(lambda: cg.growth(table1, "empirical", speeds=[20.0, -3.0]), "speeds")
    refused(lambda: cg.growth(table1, "empirical", speeds_log=SITE / "speeds.csv",
                              speed_unit="furlongs"), "speed_unit", "furlongs")
    refused(lambda: cg.growth(table1, "empirical", speeds_log=SITE / "profile.csv"),
            "profile.csv")
    refused(lambda: cg.growth(table1, "empirical", speeds_log="/no/such/log.csv"),
            "/no/such/log.csv", exc=FileNotFoundError)


def test_bad_sweep_inputs(table1):
    refused(lambda: cg.sweep(table1, "uniform", std_max=0.1, points=1), "points")
    refused(lambda: cg.sweep(table1, "uniform", std_max=0.1, width95_max=0.1), "std_max")
    refused(lambda: cg.sweep(table1, "uniform", std_max=-0.1), "std_max")
    refused(lambda: cg.sweep(table1, "uniform", std_max=0.0), "std_max")
    refused(lambda: cg.sweep(table1, "constant", std_max=0.1), "dist")
    refused(lambda: cg.sweep(table1, "uniform", std_max=0.9), "last point")


def test_bad_response_simulate_analytic_inputs(table1):
    refused(lambda: cg.response(table1, [100.0], speed_ratio=0.0), "speed_ratio")
    refused(lambda: cg.response(table1, [100.0, -1.0]), "frequency_hz[1]")
    refused(lambda: cg.response(table1, [np.nan]), "frequency_hz[0]")
    z0 = np.zeros(100)
    refused(lambda: cg.simulate(table1, z0, 2e-4, [1.0], acceleration=0.5), "acceleration")
    refused(lambda: cg.simulate(table1, z0, 2e-4, [1.0, 0.0]), "speed_ratios[1]")
    refused(lambda: cg.simulate(table1, z0, -1.0, [1.0]), "dx")
    refused(lambda: cg.simulate(table1, [np.inf], 2e-4, [1.0]), "z0[0]")
    refused(lambda: cg.analytic(table1, "step", [1.0], [0.1], wavelength=0.1), "wavelength")
    refused(lambda: cg.analytic(table1, "zigzag", [1.0], [0.1]), "profile")
    refused(lambda: cg.analytic(table1, "step", [1.0], [0.1], precision="quad"), "precision")
    refused(lambda: cg.analytic(table1, "step", [1.0], [np.nan]), "x")


def test_bad_optimize_inputs(table1):
    refused(lambda: cg.optimize(table1, min_ratio=0.9, max_ratio=0.95),
            "min_ratio = 0.9, max_ratio = 0.95")
    refused(lambda: cg.optimize(table1, 0.9, 1.1, tolerance=0.5), "tolerance")
    refused(lambda: cg.optimize(table1, 0.9, 1.1, atoms=2), "atoms")
    refused(lambda: cg.optimize(table1, 0.9, 1.1, robust_damping=(2.0, 1.0)), "robust_damping")


def test_bad_models_and_files(tmp_path):
    refused(lambda: cg.Model.preset("nope"), "nope", "table1")
    refused(lambda: cg.Model.from_toml(""), "empty")
    refused(lambda: cg.Model.from_toml("mean_speed = 'fast'\n"), "mean_speed")
    text = (SITE / "model.toml").read_text()
    refused(lambda: cg.Model.from_toml(text.replace("wear_gain", "wear_gian")), "wear_gian")
    refused(lambda: cg.Model.from_toml(text.replace("damping_ratio = 0.0021",
                                                    "damping_ratio = -1")), "damping_ratio")
    refused(lambda: cg.Model.load(tmp_path / "missing.toml"), "missing.toml",
            exc=FileNotFoundError)
    refused(lambda: cg.Model.from_physical(tmp_path / "missing.toml"), exc=FileNotFoundError)
    refused(lambda: cg.assess_site(tmp_path / "missing.toml"), exc=FileNotFoundError)
    bad = tmp_path / "site.toml"
    bad.write_text((SITE / "site.toml").read_text() + "colour = 'red'\n")
    refused(lambda: cg.assess_site(bad), "colour")
    bad.write_text(f'model = "{SITE / "model.toml"}"\nspeeds_log = "{SITE / "speeds.csv"}"\n')
    refused(lambda: cg.assess_site(bad), "passes_per_day")
    bad.write_text(f'model = "{SITE / "model.toml"}"\nspeeds_log = "{SITE / "speeds.csv"}"\n'
                   "passes_per_day = 1e9\n")
    refused(lambda: cg.assess_site(bad), "passes_per_day", "at most")
    with pytest.raises(TypeError):
        cg.growth("table1", "normal", std=0.05)


def test_a_size_past_the_memory_is_a_memory_error():
    """A size whose work would need more memory than is available now is
    refused before any work (the library's work estimate against the
    memory available), not an allocation that aborts the interpreter."""
    track = cg.Track.load(ROOT / "examples/track-60e1-discrete.toml")
    physical = cg.PhysicalModel.load(ROOT / "examples/track-60e1-physical.toml")
    refused(lambda: cg.track_summary(track, 10, 1000, points=10**11),
            "10000000000", "GB of memory", "make it smaller", exc=MemoryError)
    refused(lambda: cg.fit_model(physical, points=10**10),
            "GB of memory", "make it smaller", exc=MemoryError)
    assert cg.track_summary(track, 10, 1000, points=50)["support"] == "discrete"


def test_arrays_converted_or_refused(table1):
    f = np.linspace(100.0, 600.0, 11)
    want = cg.response(table1, f)
    for same in (f.tolist(), f.astype(np.float32).astype(np.float64), tuple(f)):
        assert cg.response(table1, same).tolist() == want.tolist()
    ints = np.arange(100, 600, 50)
    assert cg.response(table1, ints).tolist() == cg.response(table1, ints.astype(float)).tolist()
    wide = np.linspace(100.0, 600.0, 21)
    assert cg.response(table1, wide[::2]).tolist() == want.tolist()  # a strided view
    with pytest.raises(ValueError, match="1-D"):
        cg.response(table1, f.reshape(1, -1))
    with pytest.raises(TypeError, match="real numbers"):
        cg.response(table1, f + 1j)
    with pytest.raises(TypeError, match="real numbers"):
        cg.response(table1, ["100", "200"])
    with pytest.raises(ValueError, match="1-D"):
        cg.simulate(table1, np.zeros((10, 2)), 2e-4, [1.0])
    z = cg.simulate(table1, np.zeros(50, dtype=np.int64), 2e-4, [1.0])
    assert z.dtype == np.float64 and not z.any()  # a flat zero profile stays zero


def long_simulation_args(table1):
    """A simulation of about 10-30 s on two cores (2e5 points x 4e4 passes)."""
    z0 = np.zeros(200_000)
    z0[1000] = 1e-6
    return table1, z0, 2e-4, np.ones(40_000)


def test_gil_is_released_during_a_computation(table1):
    m, z0, dx, _ = long_simulation_args(table1)
    speeds = np.ones(400)  # about a tenth of a second
    started, done = threading.Event(), threading.Event()

    def work():
        started.set()
        cg.simulate(m, z0, dx, speeds)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    ticks = 0
    while not done.is_set():
        ticks += 1  # Python code runs here only while the GIL is free
        time.sleep(0.001)
    t.join()
    assert ticks >= 5


def test_ctrl_c_interrupts_a_long_simulation():
    code = textwrap.dedent("""
        import os, signal, threading, numpy as np, corrugation as cg
        # Python's own SIGINT handler, whatever this process inherited: a
        # shell running the tests in the background (`cmd &` without job
        # control) passes SIGINT on ignored, and Python then keeps it so.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        m = cg.Model.preset("table1")
        z0 = np.zeros(200_000); z0[1000] = 1e-6
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            cg.simulate(m, z0, 2e-4, np.ones(40_000))
            print("finished")
        except KeyboardInterrupt:
            print("interrupted")
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.stdout.strip() == "interrupted", r.stdout + r.stderr
