"""Running forks in parallel: the payload a worker rebuilds its walker from, the tasks, and a runner over an executor."""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass

import numpy as np

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.stability.decay import walk_decay
from bipedcli.experiments.stability.options import AnalyzeConfig, Condition, _cond
from bipedcli.experiments.stability.walker import Fell, Template, Walker
from bipedcli.infra.pool import process_pool, stop_pool
from bipedcli.settings.config import Config

# =========================================================================== running forks in parallel
_WORKER: dict[str, Walker] = {}


@dataclass(frozen=True)
class Payload:
    """What a worker needs to build its Walker (picklable; the key names the cached walker)."""

    cfg_json: str
    weights_json: str
    acfg_json: str

    @property
    def key(self) -> str:
        return hashlib.sha256("\n".join((self.cfg_json, self.weights_json, self.acfg_json)).encode()).hexdigest()[:16]

    @classmethod
    def of(cls, cfg: Config, weights: WeightFile, acfg: AnalyzeConfig) -> "Payload":
        return cls(cfg.model_dump_json(), weights.model_dump_json(), acfg.model_dump_json())


def _walker(p: Payload) -> Walker:
    w = _WORKER.get(p.key)
    if w is None:
        _WORKER.clear()
        w = _WORKER[p.key] = Walker(Config.model_validate_json(p.cfg_json), WeightFile.model_validate_json(p.weights_json),
                                    AnalyzeConfig.model_validate_json(p.acfg_json))
    return w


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


def task_walk_decay(p: Payload, force_n: float) -> dict:
    """Executor task: ``decay.walk_decay`` (the plain walk's decay after a push), beside the forks."""
    return walk_decay(Config.model_validate_json(p.cfg_json), WeightFile.model_validate_json(p.weights_json), force_n)


class _Done:
    """A finished future (the in-process runner)."""

    def __init__(self, fn, args):
        try:
            self._value, self._exc = fn(*args), None
        except BaseException as exc:  # noqa: BLE001  (re-raised by result())
            self._value, self._exc = None, exc

    def result(self):
        if self._exc is not None:
            raise self._exc
        return self._value

    def cancel(self) -> bool:
        return False


class Runner:
    """Runs tasks on a given executor, on an own process pool (``workers`` > 1; workers die with
    the command, as the sweep's), or in this process (``workers`` = 1)."""

    def __init__(self, payload: Payload, executor=None, workers: int | None = None):
        self.payload = payload
        self.executor = executor
        self.workers = max(1, workers or os.cpu_count() or 1) if executor is None else None
        self._own = None
        self._futures: list = []

    @property
    def parallel(self) -> int:
        return self.workers or 2  # an executor: at least two chunks per batch

    def submit(self, fn, *args):
        if self.executor is None and self.workers == 1:
            return _Done(fn, (self.payload, *args))
        ex = self.executor
        if ex is None:
            if self._own is None:
                self._own = process_pool(self.workers)
            ex = self._own
        fut = ex.submit(fn, self.payload, *args)
        self._futures.append(fut)
        return fut

    def points(self, tmpl: Template, cond: Condition, xs: list, local: Walker | None = None) -> list[np.ndarray]:
        """P(x) for a batch, in chunks over the workers (one point: here, on ``local``)."""
        if len(xs) == 1 and local is not None:
            return [safe_stride(local, tmpl, xs[0], cond)]
        n = max(1, min(len(xs), 2 * self.parallel))
        chunks = [xs[i::n] for i in range(n)]
        td = tmpl.__dict__
        futs = [self.submit(task_points, td, cond, [list(map(float, x)) for x in ch]) for ch in chunks]
        res = [f.result() for f in futs]
        out: list = [None] * len(xs)
        for i, r in enumerate(res):
            for j, y in enumerate(r):
                out[i + j * n] = np.asarray(y, float)
        return out

    def close(self, ok: bool) -> None:
        for f in self._futures:
            f.cancel()
        self._futures = []
        if self._own is not None:
            if ok:
                self._own.shutdown(wait=True)
            else:
                stop_pool(self._own)
            self._own = None

    def __enter__(self) -> "Runner":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(exc_type is None)
