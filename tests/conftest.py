"""Shared fixtures: one tiny synthetic recording set (and its analysis) per test session."""

from __future__ import annotations

from pathlib import Path

import pytest

TINY_TRIALS = 8
TINY_SEED = 7


@pytest.fixture(scope="session")
def tiny_synth(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Manifest of a tiny synthetic set (``TINY_TRIALS`` trials, fixed seed), rendered once."""
    from humanobs.synth import synthesize

    out = tmp_path_factory.mktemp("tiny_synth")
    return Path(synthesize(out, n_trials=TINY_TRIALS, seed=TINY_SEED))


@pytest.fixture(scope="session")
def tiny_analysis(tiny_synth: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``DIR`` of ``scalegrasp analyze`` run once (1 worker) on :func:`tiny_synth`; read-only."""
    from scalegrasp.cli import main

    out = tmp_path_factory.mktemp("tiny_analysis")
    assert main(["analyze", str(tiny_synth), "--out", str(out)]) == 0
    return out
