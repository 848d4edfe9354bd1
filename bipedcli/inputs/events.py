"""Heel strikes of the demonstrated leg: phase 0 of the learned cycle (paper, Section 4.1).

Sources, best first:
- ``force``: the vertical ground force under the foot rises through a fraction of its peak;
- ``events``: heel strikes recorded in the file (C3D 'Foot Strike' events of the
  demonstrated side, ``Demonstration.heel_strike_times``), used as they are;
- ``heel_marker``: maxima of the heel's forward position relative to the hip
  (Zeni, Richards & Higginson 2008, heel strike = most anterior heel);
- ``kinematic`` (joint angles only): the same rule on the planar leg with equal
  thigh and shank, heel forward ~ sin(hip) + sin(hip - knee), trunk upright.

Both kinematic rules come early: on the bundled recording (force plate and markers) by
0.057 s, 4.8% of the cycle, for either rule; ``demo.kinematic_delay_cycle`` corrects it.
"""

from __future__ import annotations

import numpy as np

from bipedcli.infra.errors import BipedError
from bipedcli.inputs.demonstration import Demonstration


def force_rises(t: np.ndarray, force: np.ndarray, fraction: float, min_interval_s: float) -> np.ndarray:
    """Times (linearly interpolated) where ``force`` rises through ``fraction`` of its peak."""
    thr = fraction * float(np.max(force))
    up = np.nonzero((force[:-1] < thr) & (force[1:] >= thr))[0]
    times = t[up] + (thr - force[up]) / (force[up + 1] - force[up]) * (t[up + 1] - t[up])
    return spaced(times, min_interval_s)


def spaced(times: np.ndarray, min_interval_s: float) -> np.ndarray:
    """The (sorted) ``times`` without those closer than ``min_interval_s`` after the previous one kept."""
    keep: list[float] = []
    for x in times:
        if not keep or x - keep[-1] >= min_interval_s:
            keep.append(float(x))
    return np.array(keep)


def forward_maxima(t: np.ndarray, x: np.ndarray, min_interval_s: float) -> np.ndarray:
    """Times of the maxima of ``x`` at least ``min_interval_s`` apart (parabolic refinement)."""
    dt = float(t[1] - t[0])
    prom = 0.3 * float(np.ptp(x))
    from scipy.signal import find_peaks  # here, not at import: scipy.signal takes a second to import

    idx, _ = find_peaks(x, distance=max(1, int(min_interval_s / dt)), prominence=prom)
    out = []
    for i in idx:
        if 0 < i < x.size - 1:
            a, b, c = x[i - 1], x[i], x[i + 1]
            den = a - 2 * b + c
            out.append(t[i] + (0.0 if den == 0 else 0.5 * (a - c) / den) * dt)
    return np.array(out)


def heel_strikes(demo: Demonstration, period_s: float, source: str, force_fraction: float,
                 kinematic_delay_cycle: float = 0.0) -> tuple[np.ndarray, str]:
    """Heel-strike times of the demonstrated leg and the source used.

    Kinematic estimates (heel marker, angles) are moved ``kinematic_delay_cycle`` periods later.
    """
    min_iv = 0.6 * period_s
    order = {"auto": ["force", "events", "heel_marker", "kinematic"]}.get(source, [source])
    for src in order:
        if src == "force" and demo.vertical_force is not None:
            ev = force_rises(demo.t, demo.vertical_force, force_fraction, min_iv)
        elif src == "events" and demo.heel_strike_times is not None:
            ev = spaced(np.sort(np.asarray(demo.heel_strike_times, float)), min_iv)
        elif src == "heel_marker" and demo.heel_forward is not None:
            ev = forward_maxima(demo.t, demo.heel_forward, min_iv)
        elif src == "kinematic":
            ev = forward_maxima(demo.t, np.sin(demo.hip) + np.sin(demo.hip - demo.knee), min_iv)
        else:
            if source != "auto":
                raise BipedError(f"demo.heel_strike = {source}, but the recording has no such channel")
            continue
        if ev.size:
            if src in ("heel_marker", "kinematic"):
                ev = ev + kinematic_delay_cycle * period_s
            return ev, src
        if source != "auto":
            raise BipedError(f"no heel strike found from {src}")
    raise BipedError("no heel strike found in the demonstration")
