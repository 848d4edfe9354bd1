"""A study's summary as typed records: ``StudySummary`` (summary.json, ``to_dict``), its ``BestPoint`` and
``Unique`` counts. The keys and their order are summary.json's; ``runs.study.StudyRunner.summary`` builds it
from the study, its points and the table (``study_table``)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from bipedcli.runs.study_table import METRICS, _stats, effects


@dataclass
class Unique:
    """Distinct computations behind the points: learns, walks, sweeps (equal points share them)."""

    learns: int
    walks: int
    sweeps: int


@dataclass
class BestPoint:
    """The point of the smallest D: its index, D, whether D had all its terms and how many, its values, seed."""

    point: int
    D: float
    D_complete: bool | None
    D_terms: int
    values: dict
    seed: int

    @classmethod
    def of(cls, df, points) -> "BestPoint | None":
        d = df["D"].to_numpy(float)
        if not np.isfinite(d).any():
            return None
        i = int(np.nanargmin(d))
        return cls(i, float(d[i]), bool(df["D_complete"].iloc[i]) if "D_complete" in df else None,
                   int(sum(np.isfinite(df[c].iloc[i]) for c in df if c.startswith("term_"))),
                   points[i].values, points[i].seed)


@dataclass
class StudySummary:
    """How a study went: what it is, its design and points, what was computed now, its cost, falls and failed
    sweeps, the best point by D, each metric's statistics; a one-at-a-time design adds each key's effects."""

    study: str
    description: str | None
    fingerprint: str
    stages: list[str]
    design: str | None
    keys: list[str]
    seeds: list[int]
    points: int
    unique: Unique
    computed_now: dict
    wall_time_s: float
    execute_wall_time_s: float
    workers: object
    fell: int | None
    sweep_failed: int
    best_point: BestPoint | None
    metrics: dict
    effects: dict | None = field(default=None)

    def to_dict(self) -> dict:
        out = asdict(self)
        if self.effects is None:
            out.pop("effects")
        return out


def study_summary(study, fp: str, keys: list[str], points, weights, counts: dict, df, wall: float,
                  exec_wall: float, label, one_at_a_time: bool) -> StudySummary:
    """The summary of ``study`` (its ``points``, the distinct ``weights`` learned, ``counts`` computed now) from
    its table ``df``; ``wall`` / ``exec_wall``: the whole run's and the execution's wall time."""
    stages = study.stages
    unique = Unique(len(weights), len({p.walk_fp for p in points}) if "walk" in stages else 0,
                    len({p.sweep_fp for p in points}) if "sweep" in stages else 0)
    return StudySummary(
        study=study.name, description=study.description, fingerprint=fp, stages=stages,
        design=None if study.design is None else study.design.kind, keys=keys,
        seeds=sorted(set(p.seed for p in points)), points=len(points), unique=unique, computed_now=dict(counts),
        wall_time_s=wall, execute_wall_time_s=exec_wall, workers=label,
        fell=int(df["fell"].fillna(False).astype(bool).sum()) if "fell" in df else None,
        sweep_failed=int((~df["sweep_ok"].fillna(True).astype(bool)).sum()) if "sweep_ok" in df else 0,
        best_point=BestPoint.of(df, points), metrics={m: _stats(df[m]) for m in METRICS if m in df},
        effects=effects(df, keys) if one_at_a_time else None)
