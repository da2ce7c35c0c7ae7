"""Shared fixtures of the pytest suite."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


@pytest.fixture
def rng() -> np.random.Generator:
    """A deterministic generator: every run draws the same points."""
    return np.random.default_rng(20261214)


def shared_data(*parts: str) -> Path:
    """Path into ``../shared/data``; skips the test with a clear message when it is absent."""
    path = SHARED_DATA.joinpath(*parts)
    if not path.exists():
        pytest.skip(
            f"{path} is absent (../shared/data is only present beside the project checkout)"
        )
    return path


def run_cli(*args: object, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """``schuler ARGS...`` as a user runs it (this interpreter's package), output captured."""
    return subprocess.run(
        [sys.executable, "-m", "schuler.cli", *map(str, args)],
        capture_output=True,
        text=True,
        check=False,
        cwd=cwd,
    )
