"""The sessions of docs/python.md and the README run as written, and give
the numbers their comments state (docs/model.md's values for Table 1)."""

from __future__ import annotations

import os

import pytest

from conftest import ROOT


def session(path, heading):
    text = (ROOT / path).read_text()
    return text.split(heading, 1)[1].split("```python", 1)[1].split("```", 1)[0]


def run_block(code):
    cwd = os.getcwd()
    os.chdir(ROOT)  # the examples' relative paths
    try:
        ns = {}
        exec(compile(code, "session", "exec"), ns)
        return ns
    finally:
        os.chdir(cwd)


def test_docs_python_session():
    ns = run_block(session("docs/python.md", "## A session"))
    assert ns["m"].modes[0]["frequency_hz"] == pytest.approx(297.57, abs=0.005)
    assert ns["f"][ns["lnA"].argmax()] == 298.0
    assert ns["g"]["growth_rate"] == pytest.approx(1.4836e-6, rel=1e-4)
    assert ns["g"]["grind_interval_factor"] == pytest.approx(15.63, abs=0.005)
    assert ns["p"]["growth_rate"] == pytest.approx(1.402e-6, rel=1e-3)
    assert ns["p"]["grind_interval_factor"] == pytest.approx(16.54, abs=0.005)
    # A step of 1e-7 stays a step of about 1e-7 away from its start.
    assert ns["zs"] == pytest.approx([1e-7, 1e-7, 1e-7], rel=1e-5)
    assert ns["z"].shape == ns["z0"].shape


def test_docs_real_track_session():
    ns = run_block(session("docs/python.md", "## A real track"))
    g, s, m = ns["g"], ns["s"], ns["m"]
    assert g["growth_rate"] == pytest.approx(8.871e-8, rel=1e-3)
    assert g["grind_interval_factor"] == pytest.approx(1.761, abs=5e-4)
    assert g["peak_frequency_hz"] == pytest.approx(281.7, abs=0.05)
    assert g["model"]["contact_stiffness"] == pytest.approx(1.2543e9, rel=1e-4)
    assert g["peak_at_edge"] is None
    assert list(s["grind_interval_factor"]) == pytest.approx([1, 1.299, 1.761, 1.894, 2.052],
                                                             abs=5e-4)
    assert m.is_fitted and m.fit_band_hz == (20.0, 3000.0)
    assert m.fit_error == pytest.approx(6.27e-4, abs=5e-6)
    assert (len(m.sections), m.to_dict()["order"]) == (22, 34)
    assert ns["p"]["growth_rate"] < g["baseline_growth_rate"]
    # the fit and the track agree to far better than the growth itself
    assert abs(ns["lnA_fit"] - ns["lnA"]).max() < 0.05 * abs(ns["lnA"]).max()


def test_docs_trains_session():
    g = run_block(session("docs/python.md", "### Trains"))["g"]
    assert g["growth_rate"] == pytest.approx(1.940e-7, rel=1e-3)
    assert g["growth_rate_per_wheel"] == pytest.approx(9.702e-8, rel=1e-3)
    assert g["peak_wavelength_m"] == pytest.approx(0.01667, rel=1e-3)
    assert g["grind_interval_factor"] == pytest.approx(1.628, abs=5e-4)
    assert g["wheels"] == 2


def test_docs_moving_session():
    ns = run_block(session("docs/python.md", "### The wheels rolling over the sleepers"))
    assert ns["growth"] == pytest.approx(7.82e-8, rel=1e-3)
    assert ns["z"].shape == ns["z0"].shape


def test_readme_python_session():
    ns = run_block(session("README.md", "## Python"))
    assert ns["g"]["grind_interval_factor"] == pytest.approx(15.63, abs=0.005)
