"""`schuler.integrate` next to pyins's loosely coupled filter on the same files (issue 16,
Outages).

The short version of ``bench/integration_peers.py`` (its module docs say how both filters are
set up, on the same increments, fixes, initial state and noise model): the first 420 s of the
land drive (``examples/profiles/land-drive.toml``: a 120 s rest, an acceleration to 15 m/s, a
90-degree turn at 190 s, a second acceleration at 295 s) at 100 Hz with a tactical IMU (seed
``SEED``) and 1 m / 1 Hz fixes of the antenna; two GNSS outages of 60 s, at 240 s and 360 s
(``240:60:120``: earlier and closer than the bench's ``300:60:180``, for time). Everything is
scored against the simulator's exact truth. pyins runs once, on the fixes with the outages: its
rows before the first outage are its solution with all fixes. The file takes about 30 s of CPU,
nearly all of it pyins (its Numba JIT included); on the shared 2-core machine, under a load
average of 10, 75 to 80 s of wall time.

Skipped when pyins (PyPI ``python-ins``, in ``requirements-dev.txt``) is not importable.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip(
    "pyins",
    reason="pyins is not installed (PyPI python-ins): pip install -r requirements-dev.txt",
)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

import integration_peers as peers  # noqa: E402

# pyins 1.0.1 calls `DataFrame.transpose(copy=True)` (strapdown.Integrator), deprecated in
# pandas 3: its warning is pyins's, not ours.
pytestmark = pytest.mark.filterwarnings("ignore:The copy keyword is deprecated")

SEED = 0
DURATION = 420.0
OUTAGES = (240.0, 60.0, 120.0)
# schuler's RMS of the per-outage drift may exceed pyins's by this share (the spread over
# seeds of their ratio: `test_schuler_drifts_no_more_than_pyins`).
MARGIN = 0.05


@pytest.fixture(scope="module")
def comparison() -> peers.Comparison:
    return peers.compare("tactical", SEED, DURATION, all_fixes=False, outages=OUTAGES)


def test_the_outages_are_the_core_s(comparison):
    """The windows are ``240:60:120`` cut to the drive, the fixes inside them (60 each) are
    gone from both filters' input, and dropping them here is what the core's own outage
    windows (``integrate(outages=...)``, ``analysis::outages``) do to schuler's solution."""
    assert comparison.gaps == [(240.0, 300.0), (360.0, 420.0)]
    drive = comparison.drive
    kept = peers.without(drive.fixes, comparison.gaps)
    assert len(drive.fixes["t"]) - len(kept["t"]) == 120
    assert not np.any((kept["t"] >= 240.0) & (kept["t"] < 300.0))
    core = peers.run_schuler(drive, drive.fixes, outages="240:60:120")
    assert np.array_equal(core.t, comparison.schuler_out.t)
    assert np.array_equal(core.error_ned, comparison.schuler_out.error_ned)


def test_pyins_with_all_fixes_is_at_the_fix_noise_level(comparison):
    """Its set-up is right (frames, units, sensor model, lever arm, initial covariance): with
    every fix (60 s to the first outage at 240 s) pyins's horizontal error RMS is below the
    fixes' 1 m per axis (their own horizontal RMS is 1.41 m), as schuler's; a set-up error (a
    sign of the lever arm, degrees for radians, a wrong frame) leaves metres to hundreds of
    metres."""
    ours, theirs = (peers.horizontal_rms(r) for r in (comparison.schuler_all, comparison.pyins_all))
    print(f"horizontal RMS with all fixes: schuler {ours:.3f} m, pyins {theirs:.3f} m")
    assert theirs < peers.GNSS_SIGMA
    assert ours < peers.GNSS_SIGMA


def test_schuler_drifts_no_more_than_pyins(comparison):
    """The RMS over the outages of the largest horizontal error inside each (the KF-GINS
    metric): schuler's at most pyins's times (1 + MARGIN). The two are the same kind of filter
    on the same model and agree closely: measured over seeds 0-7 (this drive and these
    outages), schuler's RMS over pyins's is 0.978 to 1.006 (mean 0.995, sd 0.009; seed 0:
    4.02 m and 4.11 m), so 5 % is six of its standard deviations above the mean, and a filter
    that drifted a tenth more than its peer would fail."""
    ours, theirs, _ = comparison.drifts()
    print(f"per-outage horizontal drift: schuler {ours.horizontal}, pyins {theirs.horizontal}")
    print(f"RMS: schuler {ours.rms}, pyins {theirs.rms}")
    assert ours.rms[0] <= theirs.rms[0] * (1.0 + MARGIN)


def test_schuler_drift_is_within_three_of_its_sigmas(comparison):
    """Per outage, schuler's largest horizontal and vertical errors are within 3 times its
    own predicted one-sigmas there (``sqrt(sigma_N^2 + sigma_E^2)`` and ``sigma_D`` at the
    outage's end), and the prediction is not vacuous: the sigma at the end of an outage is
    several times the one before it."""
    ours, _, predicted = comparison.drifts()
    print(f"horizontal drift {ours.horizontal} m, predicted 1 sigma {predicted.horizontal} m")
    print(f"vertical drift {ours.vertical} m, predicted 1 sigma {predicted.vertical} m")
    assert np.all(ours.horizontal <= 3.0 * predicted.horizontal)
    assert np.all(ours.vertical <= 3.0 * predicted.vertical)
    s = comparison.schuler_out
    assert s.sigma_ned is not None
    before = s.sigma_ned[np.searchsorted(s.t, 240.0) - 1]
    assert predicted.horizontal[0] > 3.0 * np.hypot(before[0], before[1])
