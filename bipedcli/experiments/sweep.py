"""The push test of the paper's Section 5: the largest tolerated push at every reference phase.

Every trial forks from one snapshot of the converged gait (physics with
``mjSTATE_INTEGRATION``, bit-exact, plus controller and detector state): it walks on
until phi_ref reaches the target phase, pushes the torso horizontally for
``push_duration_s`` and is judged over ``judge_s`` from the push start.

Survival (our definition, the paper gives none): not fallen, and at least
``min_progress_m`` of forward progress over the last ``progress_window_s`` of the
judge window, i.e. the robot keeps walking forward (stepping in place or backward
after a hard push is not survival). "Without phase resetting" switches phase
resetting and frequency adaptation off from the snapshot on.

Per (phase, direction, condition) series: a coarse scan in ``coarse_step_n`` steps
(continued ``scan_past_failure`` steps past the first failure), then bisection to
``resolution_n`` between the last survivor and the first failure. ``max_force_n`` is
the largest force below which every tried force survived (negative backward);
``monotonic`` is false when a larger tried force survived too.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.sweep_summary import SweepSummary, phase_from_reset
from bipedcli.experiments.trials import PushTrial, Warmup
from bipedcli.graphics.plots import sweep_figure
from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import read_text
from bipedcli.infra.outputs import (
    prepare_dir,
    remove_debris,
    stage_guard,
    table_parquet,
    to_json,
    write_atomic,
)
from bipedcli.infra.jobs import Session, Task, cached, payload_key, run_jobs
from bipedcli.robot.model import dump_with_model
from bipedcli.settings.config import Config
from bipedcli.sim.loop import WalkSimulation
from bipedcli.sim.records import resets
from bipedcli.sim.task import run_task

@dataclass(frozen=True)
class Series:
    phase_index: int
    direction: str  # forward | backward
    condition: str  # phase_reset | no_phase_reset

    @property
    def key(self) -> str:
        return f"{self.phase_index:03d}_{self.direction}_{self.condition}"


def phases(cfg: Config) -> np.ndarray:
    n = int(math.floor(2 * math.pi / cfg.sweep.phase_step_rad - 1e-9)) + 1
    return np.round(np.arange(n) * cfg.sweep.phase_step_rad, 10)


def all_series(cfg: Config) -> list[Series]:
    return [Series(i, d, c) for c in cfg.sweep.conditions for d in cfg.sweep.directions
            for i in range(len(phases(cfg)))]


def warmup_info(sim: WalkSimulation) -> dict:
    """The gait the pushes fork from: time walked, omega, mean step period of the last 20 steps."""
    periods = sim.step_periods()[-20:]
    om = [s.omega_after for s in sim.strikes]
    return {"warmup_s": float(sim.time), "n_steps": len(sim.strikes), "omega_rad_s": float(sim.ctrl.omega_ref),
            "step_period_s": float(periods.mean()) if periods.size else None,
            "omega_change_last_20_steps": (abs(om[-1] - om[-21]) / om[-1]) if len(om) > 20 else None}


def make_snapshot(cfg: Config, weights: WeightFile, with_info: bool = False):
    """Walk from standing until the gait has converged (the ``trials.Warmup`` task) and snapshot it (and,
    ``with_info``, its ``warmup_info``)."""
    sw = cfg.sweep
    sim = WalkSimulation(cfg, weights)
    run_task(sim, Warmup(cfg))
    if not with_info:
        return sim.snapshot()
    info = warmup_info(sim)
    info["converged"] = sw.warmup_tolerance is None or (info["omega_change_last_20_steps"] or 1.0) < sw.warmup_tolerance
    info["tolerance"] = sw.warmup_tolerance
    return sim.snapshot(), info


def snapshot_task(cfg_json: str, weights_json: str, checks: bool = True) -> dict:
    """Executor task: the snapshot, its warm-up info and (``checks``) the unpushed survival of each condition."""
    cfg = Config.model_validate_json(cfg_json)
    weights = WeightFile.model_validate_json(weights_json)
    snap, info = make_snapshot(cfg, weights, with_info=True)
    if not checks:
        return {"snap": snap}
    unpushed = {c: unpushed_survival(cfg_json, weights_json, snap, c) for c in cfg.sweep.conditions}
    return {"snap": snap, "warmup": info, "unpushed_survives": unpushed}


def _worker_sim(cfg_json: str, weights_json: str, snap: dict) -> tuple[WalkSimulation, dict, Config]:
    """The worker's simulation of this config and weights (``jobs.cached``: built once per worker thread)."""

    def build():
        cfg = Config.model_validate_json(cfg_json)
        return WalkSimulation(cfg, WeightFile.model_validate_json(weights_json)), cfg

    sim, cfg = cached(payload_key(cfg_json, weights_json), build)
    return sim, snap, cfg


def trial(sim: WalkSimulation, snap: dict, cfg: Config, phase: float, force: float, condition: str) -> bool:
    """One push (the ``trials.PushTrial`` task): does the robot keep walking forward?"""
    return run_task(sim, PushTrial(snap, cfg, phase, force, condition))


def bisect(run, lo: float, hi: float, resolution: float) -> tuple[float, float]:
    """Halve [lo (survived), hi (failed)] with ``run(force) -> survived`` until it is at most ``resolution`` wide."""
    while hi - lo > resolution + 1e-9:
        mid = round(0.5 * (lo + hi), 6)
        if run(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi


def search_force(test, cfg: Config, hint: float | None = None) -> tuple[float, bool, int, list]:
    """Coarse scan + bisection on a monotone-in-general test(force) -> bool; forces are magnitudes.

    With ``hint`` (the neighbouring phase's result, ``sweep.bracket = neighbour``) the bracket
    is found by stepping ``bracket_step_n`` from the hint instead of scanning up from 0 N; the
    ``scan_past_failure`` coarse steps above the failure are tried all the same.
    """
    sw = cfg.sweep
    tried: list[tuple[float, bool]] = []

    def run(f: float) -> bool:
        ok = test(f)
        tried.append((round(f, 6), ok))
        return ok

    if hint is not None and sw.bracket == "neighbour":
        return _search_from(run, tried, sw, abs(hint))

    coarse = np.round(np.arange(1, int(math.floor(sw.force_max_n / sw.coarse_step_n + 1e-9)) + 1) * sw.coarse_step_n, 6)
    ok_force, fail_force, past = 0.0, None, 0
    for f in coarse:
        ok = run(float(f))
        if fail_force is None:
            if ok:
                ok_force = float(f)
            else:
                fail_force = float(f)
        else:
            past += 1
        if fail_force is not None and past >= sw.scan_past_failure:
            break
    if fail_force is None:  # survived everything up to force_max
        return ok_force, True, len(tried), tried
    lo, hi = bisect(run, ok_force, fail_force, sw.resolution_n)
    monotonic = not any(ok and f > lo + 1e-9 for f, ok in tried)
    return lo, monotonic, len(tried), tried


def _search_from(run, tried, sw, start: float) -> tuple[float, bool, int, list]:
    step, top = sw.bracket_step_n, sw.force_max_n
    f = min(max(round(start / sw.resolution_n) * sw.resolution_n, 0.0), top)
    if f <= 1e-9:  # the neighbour tolerated nothing: start one step up
        f = min(step, top)
    f = round(f, 6)
    if run(f):
        lo, hi = f, None
        while hi is None:
            if lo >= top - 1e-9:
                return top, True, len(tried), tried  # survived everything up to force_max
            g = round(min(lo + step, top), 6)
            if run(g):
                lo = g
            else:
                hi = g
    else:
        lo, hi = 0.0, f
        while True:
            g = round(hi - step, 6)
            if g <= 1e-9:
                break
            if run(g):
                lo = g
                break
            hi = g
    fail = hi
    lo, hi = bisect(run, lo, hi, sw.resolution_n)
    for k in range(1, sw.scan_past_failure + 1):  # as the scan does: a few coarse steps past the first failure
        g = round(fail + k * sw.coarse_step_n, 6)
        if g > top + 1e-9:
            break
        run(g)
    monotonic = not any(ok and x > lo + 1e-9 for x, ok in tried)
    return lo, monotonic, len(tried), tried


def run_series(cfg_json: str, weights_json: str, snap: dict, series: Series, hint: float | None = None,
               trial_fn=None) -> dict:
    """Executor task: one (phase, direction, condition) force search. Self-contained and picklable.

    ``hint``: the neighbouring phase's tolerated force (its bracket starts there, ``sweep.bracket``).
    ``trial_fn``: the perturbation, a module-level function with ``trial``'s signature (None: ``trial``, the
    push; ``experiments.stumble.stumble_trial``: the stumble)."""
    sim, snap, cfg = _worker_sim(cfg_json, weights_json, snap)
    phase = float(phases(cfg)[series.phase_index])
    sign = 1.0 if series.direction == "forward" else -1.0
    test = trial_fn or trial
    f, monotonic, n, tried = search_force(lambda mag: test(sim, snap, cfg, phase, sign * mag, series.condition), cfg,
                                          hint=hint)
    return {"key": series.key, "phase_rad": phase, "phase_from_reset_rad": phase_from_reset(cfg, phase),
            "direction": series.direction, "phase_reset": resets(series.condition),
            "max_force_n": sign * f, "monotonic": monotonic, "n_trials": n, "bracket_from_n": hint,
            "tried": [[sign * x, ok] for x, ok in tried]}


class SeriesPlan:
    """Which series may run now, and from which bracket (``sweep.bracket``).

    ``scan``: every series at once, from 0 N. ``neighbour``: along each (direction,
    condition), every ``bracket_segment``-th phase scans from 0 N and starts a chain; each
    other phase starts from its left neighbour's result once that is in. The neighbour is
    fixed (not whichever finished first), so the table does not depend on the order
    in which results arrive: a resumed or a Dask sweep gives the same numbers.
    """

    def __init__(self, cfg: Config, done: dict[str, dict]):
        self.cfg = cfg
        self.chain = cfg.sweep.bracket == "neighbour"
        self.seg = cfg.sweep.bracket_segment
        self.done = dict(done)
        self.todo = {s.key: s for s in all_series(cfg) if s.key not in done}
        self.submitted: set[str] = set()

    def parent(self, s: Series) -> str | None:
        if not self.chain or s.phase_index % self.seg == 0:
            return None
        return Series(s.phase_index - 1, s.direction, s.condition).key

    def ready(self) -> list[tuple[Series, float | None]]:
        """Series that can be submitted now (each once), with their hint."""
        out = []
        for key, s in self.todo.items():
            if key in self.submitted:
                continue
            par = self.parent(s)
            if par is None:
                out.append((s, None))
            elif par in self.done:
                out.append((s, abs(float(self.done[par]["max_force_n"]))))
            else:
                continue
            self.submitted.add(key)
        return out

    def finished(self, row: dict) -> list[tuple[Series, float | None]]:
        self.done[row["key"]] = row
        self.todo.pop(row["key"], None)
        return self.ready()

    @property
    def remaining(self) -> int:
        return len(self.todo)


def unpushed_survival(cfg_json: str, weights_json: str, snap: dict, condition: str) -> bool:
    """Does the robot keep walking from the snapshot without any push (sanity check of a condition)?"""
    sim, snap, cfg = _worker_sim(cfg_json, weights_json, snap)
    return trial(sim, snap, cfg, 0.0, 0.0, condition)


# --------------------------------------------------------------------------- the results store
STORE_VERSION = 1
TABLE_EVERY_S = 1.0  # sweep.parquet is rewritten at most this often while a sweep runs (and at its end)
COLUMNS = ["phase_rad", "direction", "phase_reset", "max_force_n", "monotonic", "n_trials", "phase_from_reset_rad"]


def fingerprint(cfg: Config, weights: WeightFile) -> str:
    """What the results depend on: the config (less run-length and logging keys) and the weights' numbers."""
    c = dump_with_model(cfg)
    c["sim"].pop("duration_s", None)
    c["sim"].pop("log_every", None)
    c.pop("stumble", None)  # the push does not read it (a stumble sweep's fingerprint adds it: experiments.stumble)
    w = weights.model_dump(mode="json")
    w.pop("provenance", None)
    return hashlib.sha256(json.dumps([c, w], sort_keys=True).encode()).hexdigest()[:16]


class Store:
    """One JSON file per finished series under DIR/series (each written atomically), plus store.json."""

    def __init__(self, out):
        self.out = Path(out)
        self.series_dir = self.out / "series"
        self.meta_path = self.out / "store.json"

    FINAL = ("summary.json", "config.yaml", "sweep.parquet", "sweep.png", "stage.json")

    def open(self, fp: str) -> dict:
        """Open the store for fingerprint ``fp`` (the caller holds the folder's lock: ``outputs.folder_lock``)."""

        self.fp = fp
        prepare_dir(self.series_dir)
        remove_debris(self.series_dir)  # left by a killed run: never a finished series
        meta = {}
        if self.meta_path.is_file():
            try:
                meta = json.loads(read_text(self.meta_path))
            except json.JSONDecodeError:
                raise BipedError(f"{self.meta_path} is corrupt; remove {self.out} or choose another --out") from None
            if meta.get("fingerprint") != fp and not any(self.series_dir.glob("[0-9]*.json")):
                for name in self.FINAL:  # nothing was finished: start afresh, no file of the old config beside
                    (self.out / name).unlink(missing_ok=True)
                meta = {"version": STORE_VERSION, "fingerprint": fp}
                write_atomic(self.meta_path, to_json(meta))
            elif meta.get("fingerprint") != fp:
                raise BipedError(
                    f"{self.out} holds sweep results for a different config or weights (fingerprint "
                    f"{meta.get('fingerprint')}, now {fp}); choose another --out or remove {self.series_dir}")
        elif any(self.series_dir.glob("*.json")):
            raise BipedError(f"{self.series_dir} holds results without a store.json; choose another --out")
        else:
            meta = {"version": STORE_VERSION, "fingerprint": fp}
            write_atomic(self.meta_path, to_json(meta))
        return meta

    def update_meta(self, meta: dict) -> None:
        write_atomic(self.meta_path, to_json(meta))

    def done(self) -> dict[str, dict]:
        """The finished series; one of another fingerprint (a mixed store) is refused, never used."""

        rows = {}
        for p in sorted(self.series_dir.glob("[0-9]*.json")):
            try:
                r = json.loads(read_text(p))
                key = r["key"]
            except (OSError, ValueError, KeyError, TypeError):
                continue  # cannot happen with atomic writes; a damaged file is recomputed
            if r.get("fingerprint", self.fp) != self.fp:
                raise BipedError(f"{p} belongs to another sweep config (fingerprint {r.get('fingerprint')}, this "
                                 f"one {self.fp}): the store is mixed; remove {self.out} or choose another --out")
            rows[key] = r
        return rows

    def commit(self, row: dict) -> None:
        row = dict(row, fingerprint=self.fp)
        write_atomic(self.series_dir / f"{row['key']}.json", to_json(row))


def table(rows: list[dict]):
    df = pd.DataFrame([{k: r.get(k) for k in COLUMNS} for r in rows], columns=COLUMNS)
    df["direction"] = df["direction"].astype("str")
    df = df.sort_values(["phase_reset", "direction", "phase_rad"], ascending=[False, False, True])
    return df.reset_index(drop=True)


def run_sweep(cfg: Config, weights: WeightFile, out, executor=None, workers: int = 1, progress=None,
              in_flight: int | None = None, trial_fn=None, fp: str | None = None):
    """Run (or resume) the sweep into ``out``; returns (summary, table). ``executor``: any concurrent.futures.Executor.
    ``in_flight``: at most this many tasks queued at once (an executor shared with other work, as in ``biped
    reproduce``, then keeps serving the others; the table is the same); None: every ready series at once.

    Holds the folder's lock throughout (a second sweep of another config is refused, one of the same
    waits). On any exit other than success, SIGTERM and SIGHUP included, the own pool's workers are
    killed and a given executor's futures cancelled (``jobs.Session``).

    ``trial_fn`` (see ``run_series``) and ``fp``, its results' fingerprint: another perturbation than the push.
    """

    fp = fp or fingerprint(cfg, weights)
    with stage_guard(out, fp):
        job = SweepJob(cfg, weights.model_dump_json(), Store(out), fp, progress=progress, live_table=True,
                       trial_fn=trial_fn)
        with Session(executor, workers) as session:
            return run_jobs([job], session, in_flight)[0]


def sweep_figure_task(rows: list[dict]) -> bytes:
    """Executor task: sweep.png of finished rows."""
    return sweep_figure(table(rows))


class SweepJob:
    """One sweep as a job (``infra.jobs``): start -> the snapshot task (the warm-up walk, with the unpushed checks
    the store lacks); the snapshot -> the ready series (``SeriesPlan``); a series -> committed to the store, the
    series that start from it; finish -> (summary, table). ``store`` None: the rows stay in memory (the
    calibration's fitting sweep). ``figure``: sweep.png is computed as a last task (``png``). ``on_fail``: a
    warm-up that falls is handed to it (``failed``; finish then returns None) instead of raised."""

    def __init__(self, cfg: Config, weights_json: str, store: Store | None = None, fp: str | None = None,
                 progress=None, live_table: bool = False, figure: bool = False, on_fail=None, trial_fn=None):
        self.t0 = time.perf_counter()
        self.trial_fn = trial_fn  # None: the push (``trial``); another perturbation's trial (``run_series``)
        self.cfg, self.cj, self.wj = cfg, cfg.model_dump_json(), weights_json
        self.store, self.progress, self.live_table, self.figure = store, progress, live_table, figure
        self.meta = store.open(fp) if store is not None else {"fingerprint": fp}
        self.done = store.done() if store is not None else {}
        self.n_series = len(all_series(cfg))
        self.todo = self.n_series - len(self.done)
        self.on_fail, self.catch = on_fail, ((BipedError,) if on_fail is not None else ())
        self.failed: BipedError | None = None
        self.trials_run = self.checks_run = 0  # pushes computed now (all in the table); unpushed survival checks
        self.t_trials = self.t_end = None
        self.plan: SeriesPlan | None = None
        self.snap = self.png = None
        self._last_table = 0.0

    def start(self) -> list[Task]:
        if self.progress is not None:
            self.progress(len(self.done), self.n_series, 0)
        if not self.todo:
            return self._last()
        checks = "unpushed_survives" not in self.meta or "warmup" not in self.meta
        return [Task(snapshot_task, (self.cj, self.wj, checks), "snapshot")]

    def _last(self) -> list[Task]:
        return [Task(sweep_figure_task, (list(self.done.values()),), "figure")] if self.figure else []

    def _series(self, ready) -> list[Task]:
        return [Task(run_series, (self.cj, self.wj, self.snap, s, h, self.trial_fn), "series") for s, h in ready]

    def on_result(self, task: Task, value) -> list[Task]:
        if task.tag == "snapshot":
            if isinstance(value, BipedError):  # fell during the warm-up (on_fail given)
                self.failed = value
                self.on_fail(self, value)
                return []
            if "unpushed_survives" in value:
                self.meta["unpushed_survives"] = value["unpushed_survives"]
                self.meta["warmup"] = value["warmup"]
                self.checks_run = len(self.cfg.sweep.conditions)
                if self.store is not None:
                    self.store.update_meta(self.meta)
            self.snap, self.t_trials = value["snap"], time.perf_counter()
            self.plan = SeriesPlan(self.cfg, self.done)  # scan: every series now; neighbour: chains along the phases
            return self._series(self.plan.ready())
        if task.tag == "figure":
            self.png = value
            return []
        row = value
        if self.store is not None:
            self.store.commit(row)  # the store: every finished series, at once
        self.done[row["key"]] = row
        self.trials_run += row["n_trials"]
        more = self._series(self.plan.finished(row))  # the series that start from this one's result
        if self.live_table and time.perf_counter() - self._last_table > TABLE_EVERY_S:  # at most once a second
            write_atomic(self.store.out / "sweep.parquet", table_parquet(table(list(self.done.values()))))
            self._last_table = time.perf_counter()
        if self.progress is not None:
            self.progress(len(self.done), self.n_series, self.trials_run)
        if self.plan.remaining == 0:
            self.t_end = time.perf_counter()
            more += self._last()
        return more

    def finish(self):
        """(summary, table) of the sweep; None when its warm-up fell (``on_fail``)."""
        if self.failed is not None:
            return None
        rows = list(self.done.values())
        df = table(rows)
        if self.live_table:
            write_atomic(self.store.out / "sweep.parquet", table_parquet(df))
        trial_wall = (self.t_end - self.t_trials) if self.t_trials is not None else 0.0  # the trials' time
        summary = SweepSummary.of(self.cfg, rows, df, self.meta, trials_run=self.trials_run,
                                  wall_time_s=time.perf_counter() - self.t0, trial_wall_time_s=trial_wall,
                                  unpushed_checks_run=self.checks_run)
        return summary.to_dict(), df
