"""`biped study`: run the existing stages over many configurations and measure what each key does.

A study file (YAML, strict)::

    name: gains                      # optional; default: the file's stem
    description: K x alpha -> period and omega
    config: null                     # base config file (relative to this file); default: the bundled one
    base: {sim.duration_s: 40}       # fixed overrides for every point (dotted keys)
    stages: [walk, sweep]            # learn runs as needed
    design:                          # optional (none: the base point only)
      kind: grid                     # grid | one_at_a_time | random
      keys: {cpg.adaptation_gain: [0.2, 0.5, 0.8], cpg.reset_offset_rad: [0, 0.25]}
      # one_at_a_time: the base point plus each key's values, the other keys at the base
      # random: bounds: {KEY: [lo, hi]}, n: 20, seed: 0, log: [KEY], integer: [KEY]
    seeds: 1                         # N (seeds 1..N, perturbed starts) or a list; default: the config's seed

Each point is computed by the existing stages into folders named by what they depend
on: ``OUT/learn/<fp>`` (once per distinct learning config), ``OUT/walks/<fp>`` (a walk
stage) and ``OUT/sweeps/<fp>`` (a sweep stage and its resumable store), so equal points,
and points that differ only in keys a stage does not read, share that stage's result.

Everything runs on ONE executor (a process pool from ``infra.pool`` or a Dask
client's executor), driven by ``infra.jobs.run_jobs``: each point's walk (a ``MapJob``) and its
sweep (a ``sweep.SweepJob``: the snapshot and, as soon as it exists, the push series), so every
worker stays busy. Workers compute and return
bytes and rows; only this process writes (series committed to the store as they finish,
stage folders written as sets), so a kill at any moment loses at most the tasks in
flight and a rerun recomputes nothing finished. ``OUT/study.json`` records the
study's fingerprint: a changed study (other points) in the same folder is refused.

Outputs: ``study.parquet`` (one row per design point), ``study.png``, ``summary.json``.
"""

from __future__ import annotations

import contextlib
import json
import time
from pathlib import Path

from bipedcli.experiments import terrain_table as terrain_study
from bipedcli.experiments.stability.floquet import FLOQUET_FILES
from bipedcli.experiments.stability.options import AnalyzeConfig
from bipedcli.experiments.stability.prc import PRC_FILES
from bipedcli.experiments.sweep import Store, SweepJob, all_series
from bipedcli.experiments.sweep import fingerprint as sweep_fp
from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import read_text
from bipedcli.infra.jobs import MapJob, Session, run_jobs
from bipedcli.infra.outputs import (
    check_out,
    folder_lock,
    is_debris,
    prepare_dir,
    refuse_links,
    sha256_file,
    stage_guard,
    table_parquet,
    terminate_on_signals,
    to_json,
    write_atomic,
)
from bipedcli.runs.analyses import floquet_stage, prc_stage
from bipedcli.runs.records import is_current
from bipedcli.runs.stages import (
    LEARN_FILES,
    SWEEP_FILES,
    WALK_FILES,
    WALK_SUMMARY_FILES,
    _stage_fp,
    demo_path,
    learn_stage,
    walk_task,
    weights_and_inputs,
    weights_key,
    write_sweep,
    write_walk,
)
from bipedcli.runs.study_design import (
    STUDY_VERSION,
    TABLE_FILES,
    OneAtATimeDesign,
    Point,
    StudyFile,
    design_keys,
    make_points,
    study_fingerprint,
)
from bipedcli.runs.study_summary import study_summary
from bipedcli.runs.study_table import _read_json, study_figure, study_table
from bipedcli.settings.config import Config


# --------------------------------------------------------------------------- running
class _PointSweep(SweepJob):
    """A point's sweep stage as a job: the sweep job, its figure in a worker, the stage written when it is done."""

    def __init__(self, runner: "StudyRunner", p: Point):
        self.runner, self.point, self.folder = runner, p, runner.sweep_dir(p)
        super().__init__(p.cfg, runner._weights_json(p.cfg), Store(self.folder), p.sweep_fp, figure=True,
                         on_fail=runner._sweep_failed)

    def on_result(self, task, value) -> list:
        more = super().on_result(task, value)
        if task.tag == "series":
            self.runner._series_done(value)
        return more

    def finish(self):
        res = super().finish()
        if res is not None:
            self.runner._sweep_done(self, *res)
        return res


class StudyRunner:
    """Plans and runs one study into ``out``; ``run()`` returns the summary (and writes the table files)."""

    def __init__(self, study: StudyFile, out: Path, executor=None, workers: int = 1, progress=None,
                 label: str | None = None, echo=None, points: list[Point] | None = None):

        self.study = study
        self.out = check_out(out)
        refuse_links(self.out, ["learn", "walks", "sweeps", "floquet", "prc", "failed"])  # never written through
        self.executor, self.workers, self.progress = executor, workers, progress
        self.label = label or f"{workers} worker process(es)"
        self.echo = echo or (lambda m: None)
        self.points = points if points is not None else make_points(study)
        self.fp = study_fingerprint(study, self.points)
        self.counts = {"walks_computed": 0, "walks_reused": 0, "sweeps_computed": 0, "sweeps_reused": 0,
                       "series_computed": 0, "trials_computed": 0, "learns_computed": 0}

    # ---------------------------------------------------------------- folder and fingerprint
    def _check_folder(self) -> None:
        prepare_dir(self.out)
        meta_path = self.out / "study.json"
        if meta_path.is_file():
            try:
                meta = json.loads(read_text(meta_path))
            except ValueError:
                meta = None
            if not isinstance(meta, dict):
                raise BipedError(f"{meta_path} is corrupt (not a study record); remove {self.out} or choose "
                                 "another --out")
            if meta.get("fingerprint") != self.fp:
                raise BipedError(f"{self.out} holds another study ({meta.get('name')!r}, fingerprint "
                                 f"{meta.get('fingerprint')}, now {self.fp}): its points differ; choose another "
                                 f"--out or remove {self.out}")
        else:
            allowed = {"study.json", "learn", "walks", "sweeps", "floquet", "prc", "failed", *TABLE_FILES,
                       *terrain_study.FILES}
            foreign = [p.name for p in self.out.iterdir() if p.name not in allowed and not is_debris(p.name)]
            if foreign:
                raise BipedError(f"{self.out} holds {sorted(foreign)[0]}, which is not a study's; choose another --out")
            write_atomic(meta_path, to_json({"version": STUDY_VERSION, "fingerprint": self.fp, "name": self.study.name,
                                             "study": self.study.model_dump(mode="json"),
                                             "points": len(self.points)}))

    # ---------------------------------------------------------------- learning (in this process: fast)
    def _learn(self) -> None:
        self.weights: dict[str, tuple] = {}
        for p in self.points:
            cfg = p.cfg
            lfp = _stage_fp("learn", cfg, {"demo": sha256_file(demo_path(cfg))})
            p.learn_fp = lfp
            if lfp not in self.weights:
                folder = self.out / "learn" / lfp
                with folder_lock(folder, lfp):
                    if not is_current(folder, lfp, LEARN_FILES):
                        learn_stage(cfg, folder, stage_fp=lfp)
                        self.counts["learns_computed"] += 1
                w, inputs = weights_and_inputs(folder / "weights.json", cfg.model_copy(deep=True))
                self.weights[lfp] = (w, inputs, weights_key(w), w.model_dump_json())
            w, inputs, wkey, _ = self.weights[lfp]
            p.walk_fp = _stage_fp("walk", cfg, {"weights": wkey})
            p.sweep_fp = sweep_fp(cfg, w)

    @property
    def walk_files(self) -> list[str]:
        """The files a finished walk of this study holds (``StudyFile.walk_files``)."""

        return WALK_SUMMARY_FILES if self.study.walk_files == "summary" else WALK_FILES

    def walk_dir(self, p: Point) -> Path:
        return self.out / "walks" / p.walk_fp

    def sweep_dir(self, p: Point) -> Path:
        return self.out / "sweeps" / p.sweep_fp

    def failed_path(self, p: Point) -> Path:
        return self.out / "failed" / f"{p.sweep_fp}.json"

    def analysis_dir(self, kind: str, p: Point) -> Path:
        return self.out / kind / p.sweep_fp

    def _analyses(self) -> None:
        """The stability analyses of each distinct point (after its walks and sweeps): Floquet multipliers and the
        PRC (with 10% of the point's own smallest tolerated push when its sweep is a stage), on the one executor."""

        acfg = AnalyzeConfig()
        done: set = set()
        for p in self.points:
            w = self.weights[p.learn_fp][0]
            for kind, files, fn in (("floquet", FLOQUET_FILES, floquet_stage), ("prc", PRC_FILES, prc_stage)):
                folder = self.analysis_dir(kind, p)
                if kind not in self.study.stages or folder in done:
                    continue
                done.add(folder)
                if (folder / files[0]).is_file() and is_current(folder, p.sweep_fp, files):
                    continue
                extra = {"sweep_dir": self.sweep_dir(p)} if kind == "prc" and "sweep" in self.study.stages else {}
                try:
                    fn(p.cfg, w, folder, executor=self.executor, acfg=acfg, workers=self.workers,
                       stage_fp=p.sweep_fp, **extra)
                except BipedError as exc:  # a point that does not walk: recorded, the study goes on
                    self.echo(f"point {p.index}: {kind} failed: {exc}")

    # ---------------------------------------------------------------- the run
    def run(self) -> dict:
        t0 = time.perf_counter()
        with terminate_on_signals(), folder_lock(self.out, self.fp):
            from bipedcli.infra.outputs import clean_stale

            clean_stale(self.out)
            self._check_folder()
            self._learn()
            t_exec = time.perf_counter()
            self._execute()
            self._analyses()
            self.exec_wall_s = time.perf_counter() - t_exec
            return self._finish(time.perf_counter() - t0)

    def _execute(self) -> None:
        stages = self.study.stages
        walks: dict[str, Point] = {}
        sweeps: dict[str, Point] = {}
        for p in self.points:
            if "walk" in stages and p.walk_fp not in walks:
                walks[p.walk_fp] = p
            if "sweep" in stages and p.sweep_fp not in sweeps:
                sweeps[p.sweep_fp] = p
        todo_walks = []
        for wfp, p in walks.items():
            if is_current(self.walk_dir(p), wfp, self.walk_files):
                self.counts["walks_reused"] += 1
            else:
                todo_walks.append(p)

        sweep_points = [p for sfp, p in sweeps.items()
                        if not (self.failed_path(p).is_file() or is_current(self.sweep_dir(p), sfp, SWEEP_FILES))]
        self.counts["sweeps_reused"] += len(sweeps) - len(sweep_points)
        self.n_series_total = sum(len(all_series(p.cfg)) for p in sweeps.values())
        self.n_units_total = len(walks) + len(sweeps)
        self.n_units_done = self.n_units_total - len(todo_walks) - len(sweep_points)
        self.n_series_done = self.n_series_total - sum(len(all_series(p.cfg)) for p in sweep_points)
        self._report_progress()
        if not todo_walks and not sweep_points:
            return
        with contextlib.ExitStack() as locks, Session(self.executor, self.workers) as session:
            jobs: list = []
            for p in sweep_points:  # the stores: open (resume), each under its folder's lock while this runs
                locks.enter_context(folder_lock(self.sweep_dir(p), p.sweep_fp))
                jobs.append(_PointSweep(self, p))
                self.n_series_done += len(jobs[-1].done)
            for p in todo_walks:
                jobs.append(MapJob(walk_task, [(p.cfg.model_dump_json(), self._weights_json(p.cfg),
                                                self.study.walk_files)],
                                   each=lambda _, v, p=p: self._walk_done(p, *v)))
            run_jobs(jobs, session)

    def _weights_json(self, cfg: Config) -> str:
        return self.weights[_stage_fp("learn", cfg, {"demo": sha256_file(demo_path(cfg))})][3]

    def _learned_inputs(self, cfg: Config) -> dict:
        # the learning is shared by points of one demo; the robot is each point's own (added by write_walk/_sweep)
        return self.weights[_stage_fp("learn", cfg, {"demo": sha256_file(demo_path(cfg))})][1]

    def _report_progress(self) -> None:
        if self.progress is not None:
            self.progress(self.n_units_done, self.n_units_total, self.n_series_done, self.n_series_total,
                          self.counts["trials_computed"])

    def _walk_done(self, p: Point, files: dict, summary: dict) -> None:
        with stage_guard(self.walk_dir(p), p.walk_fp, expect=self.walk_files):
            write_walk(p.cfg, self._learned_inputs(p.cfg), self.walk_dir(p), dict(files), summary, p.walk_fp)
        self.counts["walks_computed"] += 1
        self.n_units_done += 1
        self._report_progress()

    def _series_done(self, row: dict) -> None:
        self.counts["series_computed"] += 1
        self.counts["trials_computed"] += row["n_trials"]
        self.n_series_done += 1
        self._report_progress()

    def _sweep_failed(self, j: _PointSweep, exc: BipedError) -> None:
        """Fell during the warm-up: the point has no sweep (recorded, not retried)."""
        path = self.failed_path(j.point)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, to_json({"fingerprint": j.point.sweep_fp, "stage": "sweep", "reason": str(exc)}))
        self.counts["sweeps_computed"] += 1
        self.n_units_done += 1
        self.n_series_done += j.todo
        self._report_progress()

    def _sweep_done(self, j: _PointSweep, summary: dict, df) -> None:
        with stage_guard(j.folder, j.point.sweep_fp, expect=SWEEP_FILES):
            write_sweep(j.cfg, self._learned_inputs(j.cfg), j.folder, summary, df, j.point.sweep_fp, self.label,
                        png=j.png)
        self.counts["sweeps_computed"] += 1
        self.n_units_done += 1
        self._report_progress()

    # ---------------------------------------------------------------- the table
    def _finish(self, wall: float) -> dict:
        
        df = self.table()
        write_atomic(self.out / "study.parquet", table_parquet(df))
        write_atomic(self.out / "study.png", study_figure(df, self.study, design_keys(self.study)))
        terrain = None
        if "walk" in self.study.stages and terrain_study.is_terrain_study(design_keys(self.study)):
            rows = [terrain_study.study_row(p.cfg, s, p.values) for p in self.points
                    if (s := _read_json(self.walk_dir(p) / "summary.json")) is not None]
            files, terrain = terrain_study.table_files(rows)
            for name, data in files.items():
                write_atomic(self.out / name, data)
        else:  # not this study's (the folder's earlier content): never left to pass for its table
            for name in terrain_study.FILES:
                (self.out / name).unlink(missing_ok=True)
        summary = self.summary(df, wall)
        if terrain is not None:
            summary["terrain"] = terrain_study.headline(terrain)
        write_atomic(self.out / "summary.json", to_json(summary))
        return summary

    def table(self):
        return study_table(self.out, self.study, self.points)

    def summary(self, df, wall: float) -> dict:
        """summary.json's (``runs.study_summary.StudySummary``)."""
        return study_summary(self.study, self.fp, design_keys(self.study), self.points, self.weights, self.counts, df,
                             wall, getattr(self, "exec_wall_s", 0.0), self.label,
                             isinstance(self.study.design, OneAtATimeDesign)).to_dict()

