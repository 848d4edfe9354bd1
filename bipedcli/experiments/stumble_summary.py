"""A stumble sweep's summary as typed records: ``StumbleSummary`` (summary.json, ``to_dict``), its per condition
results ``StumbleTolerance`` and the phase-by-phase ``Comparison`` of the two conditions.

The keys and their order are summary.json's: the push sweep's (``SweepSummary.to_dict``, without its score
and push description) with the stumble's told in its place, then the stumble's own.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from bipedcli.settings.config import Config
from bipedcli.sim.records import condition_name


@dataclass
class Comparison:
    """With against without phase resetting, phase by phase: tolerated magnitudes (N), their means, and at how
    many phases resetting tolerates more / less / the same (within ``equal_within_n``, the search's resolution)."""

    n_phases: int
    mean_with_n: float
    mean_without_n: float
    min_with_n: float
    min_without_n: float
    ratio_of_means: float | None
    phases_with_more: int
    phases_with_less: int
    phases_equal: int
    equal_within_n: float

    @classmethod
    def of(cls, df, resolution: float = 0.0) -> "Comparison | None":
        """From a stumble table (``phase_rad``, ``phase_reset``, ``max_force_n``); None without a phase both
        conditions were swept at."""
        w = df[df["phase_reset"]].set_index("phase_rad")["max_force_n"].abs()
        wo = df[~df["phase_reset"]].set_index("phase_rad")["max_force_n"].abs()
        both = w.index.intersection(wo.index)
        if not len(both):
            return None
        a, b = w.loc[both], wo.loc[both]
        tol = resolution + 1e-9
        return cls(int(len(both)), float(a.mean()), float(b.mean()), float(a.min()), float(b.min()),
                   float(a.mean() / b.mean()) if b.mean() > 0 else None, int((a > b + tol).sum()),
                   int((a < b - tol).sum()), int((abs(a - b) <= tol).sum()), resolution)


def comparison(df, resolution: float = 0.0) -> dict:
    """``Comparison.of`` as summary.json holds it ({} without common phases)."""
    c = Comparison.of(df, resolution)
    return asdict(c) if c else {}


@dataclass
class StumbleTolerance:
    """One condition over the phases: the tolerated stumble's magnitudes (N and body weights), where the
    smallest was, how many stumbles caught a foot in the air, the phases swept."""

    min_n: float
    max_n: float
    mean_n: float
    min_bw: float
    max_bw: float
    mean_bw: float
    min_at_phase_rad: list[float]
    feet_in_air: int
    n_phases: int

    @classmethod
    def of(cls, sel, bw: float) -> "StumbleTolerance":
        """``sel``: one condition's rows of the table (``with_catches``'s columns); ``bw``: the robot's weight."""
        mags = sel["max_force_n"].abs()
        return cls(float(mags.min()), float(mags.max()), float(mags.mean()), float(mags.min() / bw),
                   float(mags.max() / bw), float(mags.mean() / bw), sel.loc[mags == mags.min(), "phase_rad"].tolist(),
                   int(sel["foot_in_air"].fillna(False).astype(bool).sum()), int(len(sel)))


@dataclass
class StumbleSummary:
    """How a stumble sweep went: the push sweep's record (``sweep``: its keys but score and push) with the
    stumble's search and survival told, and what was applied, the robot's weight, the comparison, the
    tolerances per condition."""

    sweep: dict
    kind: str
    stumble: str
    search: str
    body_weight_n: float
    duration_s: float
    resolution_n: float
    comparison: Comparison | None
    survival_definition: str
    tolerance: dict[str, StumbleTolerance]

    @classmethod
    def of(cls, cfg: Config, summary: dict, df, bw: float) -> "StumbleSummary":
        """``summary``: the push sweep's (``SweepSummary.to_dict``) of the stumble trials; ``df``: the table with
        the caught feet (``with_catches``); ``bw``: the robot's weight (N)."""
        st, sw = cfg.stumble, cfg.sweep
        tol = {}
        for reset in (True, False):
            sel = df[df["phase_reset"] == reset]
            if len(sel):
                tol[condition_name(reset)] = StumbleTolerance.of(sel, bw)
        return cls(
            sweep={k: v for k, v in summary.items() if k not in ("score", "push")}, kind="stumble",
            stumble=(f"horizontal force against the walk (-x) at the swinging foot's site, on its body, for "
                     f"{st.duration_s:g} s at phi_ref = 0, {sw.phase_step_rad:g}, ... rad; the swinging foot: the "
                     "one off the ground, else the one the reference phase swings"),
            search=f"coarse {st.coarse_step_n:g} N steps to {st.force_max_n:g} N, then bisection to {st.resolution_n:g} N",
            body_weight_n=bw, duration_s=st.duration_s, resolution_n=st.resolution_n,
            comparison=Comparison.of(df, st.resolution_n),
            survival_definition=(f"not fallen and >= {sw.min_progress_m:g} m forward progress in the last "
                                 f"{sw.progress_window_s:g} s of {sw.judge_s:g} s from the stumble's start"),
            tolerance=tol)

    def to_dict(self) -> dict:
        """summary.json: the sweep's keys in their order (search and survival_definition replaced in place),
        then the stumble's."""
        out = dict(self.sweep)
        for f in fields(self):
            if f.name == "sweep":
                continue
            v = getattr(self, f.name)
            if f.name == "comparison":
                v = asdict(v) if v else {}
            elif f.name == "tolerance":
                v = {k: asdict(t) for k, t in v.items()}
            out[f.name] = v
        return out
