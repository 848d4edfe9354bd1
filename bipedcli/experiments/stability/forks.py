"""Running forks in parallel: the payload a worker rebuilds its walker from, the tasks, and a runner over an executor."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.stability.decay import walk_decay
from bipedcli.experiments.stability.options import AnalyzeConfig, Condition, _cond
from bipedcli.experiments.stability.walker import Fell, Template, Walker
from bipedcli.infra.jobs import Session, apply, cached, payload_key, run_map
from bipedcli.settings.config import Config

# =========================================================================== running forks in parallel
@dataclass(frozen=True)
class Payload:
    """What a worker needs to build its Walker (picklable; the key names the cached walker)."""

    cfg_json: str
    weights_json: str
    acfg_json: str

    @property
    def key(self) -> str:
        return payload_key(self.cfg_json, self.weights_json, self.acfg_json)

    @classmethod
    def of(cls, cfg: Config, weights: WeightFile, acfg: AnalyzeConfig) -> "Payload":
        return cls(cfg.model_dump_json(), weights.model_dump_json(), acfg.model_dump_json())


def _walker(p: Payload) -> Walker:
    """The worker's walker of this payload (``jobs.cached``: built once per worker thread)."""
    return cached(p.key, lambda: Walker(Config.model_validate_json(p.cfg_json),
                                        WeightFile.model_validate_json(p.weights_json),
                                        AnalyzeConfig.model_validate_json(p.acfg_json)))


def _template(d: dict) -> Template:
    return d if isinstance(d, Template) else Template(**d)


def safe_stride(w: Walker, t: Template, x, c: Condition) -> np.ndarray:
    """P(x), or NaN everywhere if the stride falls (Newton then damps its step)."""
    try:
        return w.stride(t, np.asarray(x, float), c)
    except Fell:
        return np.full(len(c.names), np.nan)


def task_points(p: Payload, tmpl: dict, cond: str, xs: list) -> list:
    """Executor task: P(x) for each x (one stride each; NaN for a stride that falls)."""
    w, t, c = _walker(p), _template(tmpl), _cond(cond)
    return [safe_stride(w, t, x, c) for x in xs]


def task_strides(p: Payload, tmpl: dict, cond: str, x, n: int) -> list:
    """Executor task: the sections of one continuous fork of ``n`` strides from x."""
    w = _walker(p)
    return w.strides(_template(tmpl), np.asarray(x, float), _cond(cond), n)


def task_walk_decay(p: Payload, force_n: float, starts: int) -> dict:
    """Executor task: ``decay.walk_decay`` (the plain walk's decay after a push, averaged over ``starts``), beside
    the forks."""
    return walk_decay(Config.model_validate_json(p.cfg_json), WeightFile.model_validate_json(p.weights_json), force_n,
                      starts=starts)


class Runner:
    """Runs tasks on a given executor, on an own process pool (``workers`` > 1; workers die with
    the command, as the sweep's), or in this process (``workers`` = 1): a ``jobs.Session``."""

    def __init__(self, payload: Payload, executor=None, workers: int | None = None):
        self.payload = payload
        self.workers = max(1, workers or os.cpu_count() or 1) if executor is None else None
        self.session = Session(executor, self.workers or 1, inline=True)

    @property
    def parallel(self) -> int:
        return self.workers or 2  # an executor: at least two chunks per batch

    def submit(self, fn, *args):
        """One task now (its future): for work that overlaps what follows (the Floquet analysis's walk check)."""
        return self.session.submit(fn, self.payload, *args)

    def map(self, calls: list[tuple], catch: tuple = ()) -> list:
        """``[fn(payload, *args) for fn, *args in calls]`` on the executor at once (``jobs.run_map``); an exception
        of ``catch`` types in the list in place of its value."""
        return run_map(apply, [(fn, self.payload, *args) for fn, *args in calls], self.session, catch=catch)

    def points(self, tmpl: Template, cond: Condition, xs: list, local: Walker | None = None) -> list[np.ndarray]:
        """P(x) for a batch, in chunks over the workers (one point: here, on ``local``)."""
        if len(xs) == 1 and local is not None:
            return [safe_stride(local, tmpl, xs[0], cond)]
        n = max(1, min(len(xs), 2 * self.parallel))
        chunks = [xs[i::n] for i in range(n)]
        td = tmpl.__dict__
        res = self.map([(task_points, td, cond, [list(map(float, x)) for x in ch]) for ch in chunks])
        out: list = [None] * len(xs)
        for i, r in enumerate(res):
            for j, y in enumerate(r):
                out[i + j * n] = np.asarray(y, float)
        return out

    def close(self, ok: bool) -> None:
        self.session.close(ok)

    def __enter__(self) -> "Runner":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(exc_type is None)
