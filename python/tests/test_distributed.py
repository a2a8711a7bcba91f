"""corrugation.distributed on a LocalCluster(n_workers=2): the results
equal the serial calls, in input order; a failed site or model is reported
with its path (index) and error and does not stop the others. Also runs
the network example on 20 synthetic sites (the CI version of the 200)."""

from __future__ import annotations

import importlib.util
import os

import pytest

import corrugation as cg

from conftest import ROOT

distributed = pytest.importorskip("dask.distributed")
from corrugation.distributed import (  # noqa: E402
    assess_sites,
    failures,
    growth_map,
    serial_assess_sites,
    serial_growth_map,
)

NETWORK = ROOT / "examples/network"


def load(name):
    spec = importlib.util.spec_from_file_location(name, NETWORK / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def client():
    # Workers with the library held to one thread: the results must not
    # depend on it (they equal the serial calls, made with all cores).
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                       dashboard_address=":0", processes=True,
                                       env={"RAYON_NUM_THREADS": "1"})
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def network(tmp_path_factory):
    out = tmp_path_factory.mktemp("network")
    paths = load("generate").generate(20, str(out / "sites"))
    return out, paths


def test_growth_map_equals_serial(client, table1):
    models = [table1.with_damping_scale(k) for k in (0.5, 1.0, 2.0, 4.0)]
    bad = cg.Model.from_toml(table1.to_toml().replace("damping_ratio = 0.0021",
                                                      "damping_ratio = 1e-8"))
    models.insert(2, bad)
    got = growth_map(client, models, dist="normal", std=0.04)
    want = serial_growth_map(models, dist="normal", std=0.04)
    assert got == want
    assert [r.get("grind_interval_factor") is not None for r in got] == \
        [True, True, False, True, True]
    (f,) = failures(got)
    assert f["index"] == 2 and f["error_type"] == "ValueError" and "damping_ratio" in f["error"]
    assert got[0] == cg.growth(models[0], "normal", std=0.04)


def test_assess_sites_equals_serial_in_order(client, network, tmp_path):
    # Six of the network's sites, two failures among them: the order and
    # the failures' places are what is checked (the 20 sites run in the
    # network example's test below).
    paths = network[1][:6]
    broken = tmp_path / "broken.toml"
    broken.write_text('model = "nope.toml"\nspeeds_log = "nope.csv"\npasses_per_day = 100\n')
    missing = str(tmp_path / "missing" / "site.toml")
    sites = paths[:3] + [str(broken)] + paths[3:] + [missing]
    got = assess_sites(client, sites)
    want = serial_assess_sites(sites)
    assert got == want
    assert len(got) == len(sites)
    assert [r["site"] for r in got if "site" in r] == paths
    bad = failures(got)
    assert [b["path"] for b in bad] == [str(broken), missing]
    assert [b["error_type"] for b in bad] == ["FileNotFoundError", "FileNotFoundError"]
    assert "nope.toml" in bad[0]["error"]


def test_network_example_runs_on_20_sites(network):
    out, paths = network
    rc = load("run").main(["--sites", str(out / "sites"), "--out", str(out), "--workers", "2",
                           "--no-progress"])
    assert rc == 0
    lines = (out / "network.csv").read_text().splitlines()
    assert len(lines) == 21 and lines[0].startswith("site,mean_speed_kmh,")
    # Each row is its site's assessment: check one against the serial call.
    row = dict(zip(lines[0].split(","), lines[5].split(",")))
    a = cg.assess_site(paths[4])
    assert float(row["growth_rate"]) == pytest.approx(a["observed"]["growth_rate"], rel=1e-5)
    assert float(row["optimal_gain"]) == pytest.approx(
        a["optimal"]["improvement_over_observed"], rel=1e-5)
    assert os.path.exists(out / "network.md")


def test_growth_map_passes_a_train(client):
    # The train (a pickled corrugation.Train) goes through to the workers
    # with the other keywords: the same JSON as the serial and the direct
    # calls, per train pass of the two-axle bogie.
    track = cg.PhysicalModel.load(ROOT / "examples/track-60e1-physical.toml")
    bogie = cg.Train.load(ROOT / "examples/train-bogie.toml")
    kwargs = dict(dist="normal", std=0.05, fmin=600.0, fmax=1500.0, train=bogie)
    got = growth_map(client, [track, track], **kwargs)
    assert got == serial_growth_map([track, track], **kwargs)
    assert got[0] == got[1] == cg.growth(track, **kwargs)
    assert got[0]["wheels"] == 2 and failures(got) == []
