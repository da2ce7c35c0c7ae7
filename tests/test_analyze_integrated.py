"""`schuler.analyze.integrated_montecarlo` and `schuler analyze integrated` against the exact
truth: the filter's consistency (NEES, whiteness of the innovations) and its outage drift
against the covariance's prediction, the same runs on threads and on a Dask cluster.

The core's 100-run cases (tactical and consumer, land drive and flight) are
`crates/schuler/tests/integration_montecarlo.rs`; these are the short Python versions.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run_cli as run

from schuler import analyze
from schuler.simulate import gnss_model, grade_model

LAND = "examples/profiles/land-drive.toml"


def estimable(name):
    """The grade's one-sigmas without the terms the filter does not estimate (misalignment,
    g-sensitivity, quantisation): what a consistency check of the filter draws from."""
    model = grade_model(name)
    for triad in ("gyro", "accel"):
        model[triad]["misalignment"] = [[0.0] * 3] * 3
        model[triad]["quantum"] = None
    model["g_sensitivity"] = [[0.0] * 3] * 3
    return model


@pytest.fixture(scope="module")
def outage_runs():
    g = gnss_model(1.0, (1.0, 2.0, 0.1), lever_arm=(0.5, 0.0, -1.2), outages="300:60:180")
    return analyze.integrated_montecarlo(LAND, estimable("tactical"), 24, g, zupt=True, seed=3)


def test_the_filter_is_consistent_with_the_errors_it_models(outage_runs):
    """24 runs of the 26-minute land drive: the mean NEES of all nine within the 95 % interval
    of the mean of 24 (the rows are correlated: the mean over the rows, not each row), each
    block not optimistic; the whitened innovations' autocorrelation within twice the white
    bound; every fix outside the outages used."""
    c = outage_runs.consistency()
    print(c)
    lo, hi = c["interval"][3]
    assert lo <= c["mean_nees"][3] <= hi
    for b in range(3):
        assert 0.7 * 3 <= c["mean_nees"][b] <= c["interval"][b][1], (b, c["mean_nees"][b])
    assert np.all(np.abs(c["autocorrelation"]) <= 2.0 * np.asarray(c["white_bound"]))
    assert np.all(outage_runs.rejected <= 3)
    assert outage_runs.nees.shape == (24, len(outage_runs.t), 4)


def test_outage_drift_is_what_the_covariance_predicts(outage_runs):
    """60 s outages every 180 s after 300 s (tactical): the RMS over the runs of each outage's
    largest horizontal error is not above the filter's prediction by more than 35 % (24 runs:
    the RMS of a two-dimensional error scatters by about 1/sqrt(24) = 20 %) and not below half
    of it; over all outages within 15 %. Measured: 4.9 m against 5.5 m predicted over all,
    per outage 0.61 to 1.03 of the prediction (the third, 660-720 s, lowest: the heading is
    held pessimistic on the land drive, see `crates/schuler/tests/integration_montecarlo.rs`)."""
    s = outage_runs.outage_summary()
    assert s is not None and len(s["per_outage"]) == 7
    print(s["all"])
    for o in s["per_outage"]:
        assert 0.5 <= o["horizontal"] / o["predicted_horizontal"] <= 1.35, o
    assert s["all"]["horizontal"] == pytest.approx(s["all"]["predicted_horizontal"], rel=0.15)


def test_the_runs_are_the_same_on_threads_and_on_a_dask_cluster():
    distributed = pytest.importorskip("distributed")
    g = gnss_model(1.0, (1.0, 2.0), seed=4)
    kwargs = {"seed": 5, "rate_hz": 50.0, "row_seconds": 10.0}
    one = analyze.integrated_montecarlo(LAND, "tactical", 4, g, threads=1, **kwargs)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        remote = analyze.integrated_montecarlo(
            LAND, "tactical", 4, g, scheduler=cluster.scheduler_address, chunk=1, **kwargs
        )
    assert np.array_equal(one.errors, remote.errors) and np.array_equal(one.nees, remote.nees)
    pairs = zip(one.innovations, remote.innovations, strict=True)
    assert all(np.array_equal(a, b) for a, b in pairs)
    other = analyze.integrated_montecarlo(LAND, "tactical", 4, g, **{**kwargs, "seed": 6})
    assert not np.array_equal(one.errors, other.errors)


def test_cli_prints_the_consistency_and_refuses_without_sigmas():
    result = run("analyze", "integrated", LAND, "--grade", "tactical", "--runs", 4, "--gnss-sigma",
                 "1,2,0.1", "--rate", 50, "--row", 5, "--zupt", "--json", "-q")  # fmt: skip
    assert result.returncode == 0, result.stderr
    d = json.loads(result.stdout)
    assert d["runs"] == 4 and len(d["consistency"]["mean_nees"]) == 4 and d["outages"] is None
    result = run("analyze", "integrated", LAND, "--grade", "tactical", "--runs", 4)
    assert result.returncode != 0 and "--gnss-sigma" in result.stderr
