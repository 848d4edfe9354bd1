"""A sweep's summary as a typed record: ``SweepSummary`` (summary.json, ``to_dict``), its per condition and
direction results ``Tolerance`` (the paper's way of reporting: the largest and smallest tolerated force).

The keys and their order are summary.json's; ``experiments.sweep.SweepJob.finish`` builds it from the
series' rows, the table and the store's meta (warm-up, unpushed checks, fingerprint).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from bipedcli.experiments import score as sc
from bipedcli.robot.model import robot_weight_n
from bipedcli.settings.config import Config
from bipedcli.sim.records import resets


def phase_from_reset(cfg: Config, phase: float) -> float:
    """The push phase measured from the reset point phi_ref - alpha (the paper's simulation resets without offset)."""
    return float(round((phase - cfg.cpg.reset_offset_rad) % (2 * math.pi), 10))


@dataclass
class Tolerance:
    """One condition and direction over the phases: the tolerated force's extremes (signed: backward
    negative) and where, its mean, the trials a series took, the phases whose search was not monotonic."""

    max_force_n: float
    max_at_phase_rad: list[float]
    min_force_n: float
    min_at_phase_rad: list[float]
    max_at_phase_from_reset_rad: list[float]
    min_at_phase_from_reset_rad: list[float]
    trials_per_series: float
    mean_force_n: float
    n_phases: int
    non_monotonic_phases_rad: list[float]

    @classmethod
    def of(cls, cfg: Config, sel: list[dict], direction: str) -> "Tolerance":
        mags = np.array([abs(r["max_force_n"]) for r in sel])
        ph = np.array([r["phase_rad"] for r in sel])
        sign = 1.0 if direction == "forward" else -1.0
        hi, lo = mags.max(), mags.min()
        at_hi, at_lo = ph[np.isclose(mags, hi)], ph[np.isclose(mags, lo)]
        return cls(sign * float(hi), at_hi.tolist(), sign * float(lo), at_lo.tolist(),
                   [phase_from_reset(cfg, x) for x in at_hi], [phase_from_reset(cfg, x) for x in at_lo],
                   float(np.mean([r["n_trials"] for r in sel])), sign * float(mags.mean()), len(sel),
                   [r["phase_rad"] for r in sel if not r["monotonic"]])


def tolerances(rows: list[dict], cfg: Config) -> dict[str, Tolerance]:
    """``{"<condition>.<direction>": Tolerance}`` over the series' rows (ties listed by phase)."""
    out = {}
    rows = sorted(rows, key=lambda r: r["key"])
    for cond in cfg.sweep.conditions:
        for d in cfg.sweep.directions:
            sel = [r for r in rows if r["direction"] == d and r["phase_reset"] == resets(cond)]
            if sel:
                out[f"{cond}.{d}"] = Tolerance.of(cfg, sel, d)
    return out


def summarise(rows: list[dict], cfg: Config) -> dict:
    """summary.json's ``results``: ``tolerances`` as plain dicts."""
    return {k: asdict(v) for k, v in tolerances(rows, cfg).items()}


@dataclass
class SweepSummary:
    """How a sweep went (summary.json): counts and cost, the warm-up and the unpushed checks, the results per
    condition and direction, the score D against the paper, and what was applied, judged and searched."""

    trials_run: int  # pushes computed by this run: at most trials_total
    wall_time_s: float
    trial_wall_time_s: float
    series: int
    trials_total: int
    trials_per_series: float | None
    bracket: str
    unpushed_survives: dict | None
    warmup: dict | None
    results: dict[str, Tolerance]
    score: dict
    survival_definition: str
    push: str
    robot_weight_n: float  # the forces scale with the robot: the weight they are compared with
    force_max_body_weights: float
    search: str
    phase_axes: str
    fingerprint: str
    unpushed_checks_run: int

    @classmethod
    def of(cls, cfg: Config, rows: list[dict], df, meta: dict, trials_run: int, wall_time_s: float,
           trial_wall_time_s: float, unpushed_checks_run: int) -> "SweepSummary":
        rows = sorted(rows, key=lambda r: r["key"])  # ties of max/min listed by phase, whatever the completion order
        sw = cfg.sweep
        warm = meta.get("warmup")
        n_trials = sum(r["n_trials"] for r in rows)
        weight = robot_weight_n(cfg.robot)
        search = f"coarse {sw.coarse_step_n:g} N steps to {sw.force_max_n:g} N, then bisection to {sw.resolution_n:g} N"
        if sw.bracket == "neighbour":
            search += (f"; all but every {sw.bracket_segment}th phase start from the previous phase's result in "
                       f"{sw.bracket_step_n:g} N steps")
        return cls(
            trials_run=trials_run, wall_time_s=wall_time_s, trial_wall_time_s=trial_wall_time_s, series=len(rows),
            trials_total=int(n_trials), trials_per_series=float(n_trials / len(rows)) if rows else None,
            bracket=sw.bracket, unpushed_survives=meta.get("unpushed_survives"), warmup=warm,
            results=tolerances(rows, cfg), score=sc.score(sc.numbers(None, df, warm), floor_n=sw.resolution_n),
            survival_definition=(f"not fallen and >= {sw.min_progress_m:g} m forward progress in the last "
                                 f"{sw.progress_window_s:g} s of {sw.judge_s:g} s from the push start"),
            push=f"horizontal force on the torso for {sw.push_duration_s:g} s at phi_ref = 0, {sw.phase_step_rad:g}, ... rad",
            robot_weight_n=weight, force_max_body_weights=sw.force_max_n / weight, search=search,
            phase_axes=("phase_rad: phi_ref at the push; phase_from_reset_rad: phi_ref - alpha (mod 2 pi), from the "
                        f"reset point (alpha = {cfg.cpg.reset_offset_rad:g} rad; the paper's simulation resets "
                        "without offset)"),
            fingerprint=meta["fingerprint"], unpushed_checks_run=unpushed_checks_run)

    def to_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["results"] = {k: asdict(v) for k, v in self.results.items()}
        return out
