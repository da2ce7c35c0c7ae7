"""``schuler report``: a self-contained HTML page of a navigation run whose every figure is an
embedded PNG that decodes, the same figures as PNG files, the errors against the truth with the
grade's envelopes, and the self-test findings. (Rendering in a headless browser is issue 9's.)"""

from __future__ import annotations

import base64
import re
from pathlib import Path

from conftest import run_cli as run

from schuler.simulate import grade_model, simulate, write_outputs

ROOT = Path(__file__).resolve().parents[1]


def test_report_of_a_simulated_flight(tmp_path):
    flight = ROOT / "examples" / "profiles" / "flight.toml"
    sim = simulate(flight, rate_hz=50.0, errors=grade_model("navigation", seed=3), progress=False)
    write_outputs(sim, tmp_path)
    nav, truth, imu = tmp_path / "nav.csv", tmp_path / "truth.csv", tmp_path / "imu.csv"
    result = run("navigate", imu, "--init", truth, "-o", nav, "-q")
    assert result.returncode == 0, result.stderr
    page = tmp_path / "out" / "report.html"
    result = run("report", nav, "--truth", truth, "--imu", imu, "--grade", "navigation",
                 "-o", page)  # fmt: skip
    assert result.returncode == 0, result.stderr
    text = page.read_text()
    images = re.findall(
        r'<img class="figure" alt="([^"]+)" src="data:image/png;base64,([^"]+)"', text
    )
    names = [alt for alt, _ in images]
    assert names == [
        "Trajectory",
        "Height, velocity and attitude",
        "Errors against the truth",
        "Navigation and guidance parameters",
    ]
    for _, data in images:
        assert base64.b64decode(data)[:8] == b"\x89PNG\r\n\x1a\n"
    for stem in ("trajectory", "state", "errors", "parameters"):
        assert (tmp_path / "out" / f"report-{stem}.png").stat().st_size > 10_000
    assert "known-answer test" in text and "8 of 8 pass" in text
    assert "Self-test of" in text and "largest errors" in text
    assert "linear covariance of the navigation grade" in text
