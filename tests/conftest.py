"""Shared helpers: synthetic gait-like demonstrations and the optional shared recordings."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED_DATA = ROOT.parent / "shared" / "data"
BUNDLED_DEMO = ROOT / "demos" / "moore2015_subject7_rawdata.txt"


def gait_signals(period: float, duration: float, rate: float = 100.0, noise: float = 0.0, drift: float = 0.0,
                 seed: int = 0, phase0: float = 0.3):
    """Hip- and knee-like angles (deg) with harmonics, white noise and a linear drift."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration, 1.0 / rate)
    w = 2 * np.pi * t / period + phase0
    hip = 18 * np.cos(w) + 4 * np.sin(2 * w + 0.4) + 1.5 * np.cos(3 * w) + 10
    knee = 30 - 25 * np.cos(w + 0.9) + 12 * np.cos(2 * w - 0.7) + 3 * np.sin(3 * w + 1.1) + 4 * np.cos(4 * w)
    hip = hip + drift * t + noise * rng.standard_normal(t.size)
    knee = knee + 0.5 * drift * t + noise * rng.standard_normal(t.size)
    return t, hip, knee


def write_csv(path: Path, t, hip, knee, header=("time_s", "hip_flexion_deg", "knee_flexion_deg")) -> Path:
    rows = [",".join(header)] + [f"{a:.5f},{b:.5f},{c:.5f}" for a, b, c in zip(t, hip, knee)]
    path.write_text("\n".join(rows) + "\n")
    return path


@pytest.fixture
def synthetic_csv(tmp_path):
    t, hip, knee = gait_signals(1.1, 8.0, noise=0.3)
    return write_csv(tmp_path / "demo.csv", t, hip, knee)


def shared(path: str) -> Path:
    p = SHARED_DATA / path
    if not p.is_file():
        pytest.skip(f"shared recording {p} not present")
    return p
