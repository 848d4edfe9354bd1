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

Everything runs on ONE executor (a process pool from ``sweep.process_pool`` or a Dask
client's executor): each point's walk, its sweep snapshot and, as soon as the snapshot
exists, its push series, so every worker stays busy. Workers compute and return
bytes and rows; only this process writes (series committed to the store as they finish,
stage folders written as sets), so a kill at any moment loses at most the tasks in
flight and a rerun recomputes nothing finished. ``OUT/study.json`` records the
study's fingerprint: a changed study (other points) in the same folder is refused.

Outputs: ``study.parquet`` (one row per design point), ``study.png``, ``summary.json``.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import Field, ValidationError, model_validator

from . import terrain_study
from .config import Config, Int, _Strict, bundled_config, format_validation_error, load_config, read_yaml_file
from .errors import BipedError

STUDY_VERSION = 1
STAGES = ("walk", "sweep", "floquet", "prc")  # floquet, prc: the stability analyses (biped analyze), per point
TABLE_FILES = ("study.parquet", "study.png", "summary.json")


# --------------------------------------------------------------------------- the study file
class GridDesign(_Strict):
    kind: Literal["grid"]
    keys: dict[str, list[Any]] = Field(description="config key -> values; every combination is a point")


class OneAtATimeDesign(_Strict):
    kind: Literal["one_at_a_time"]
    keys: dict[str, list[Any]] = Field(description="config key -> values, each tried with the other keys at the base")


class RandomDesign(_Strict):
    kind: Literal["random"]
    bounds: dict[str, tuple[float, float]] = Field(description="config key -> [low, high], uniform")
    n: Int = Field(ge=1, le=10000)
    seed: Int = Field(0, ge=0)
    log: list[str] = Field([], description="keys drawn log-uniformly (bounds > 0)")
    integer: list[str] = Field([], description="keys rounded to integers")

    @model_validator(mode="after")
    def _check(self) -> "RandomDesign":
        for k, (lo, hi) in self.bounds.items():
            if not lo <= hi:
                raise ValueError(f"design.bounds.{k}: low must not exceed high")
            if k in self.log and lo <= 0:
                raise ValueError(f"design.bounds.{k}: a log-uniform key needs bounds > 0")
        for k in self.log + self.integer:
            if k not in self.bounds:
                raise ValueError(f"design: {k} has no bounds")
        return self


Design = Annotated[Union[GridDesign, OneAtATimeDesign, RandomDesign], Field(discriminator="kind")]


class StudyFile(_Strict):
    name: str | None = None
    description: str = ""
    config: str | None = None
    base: dict[str, Any] = {}
    stages: list[Literal["walk", "sweep", "floquet", "prc"]] = ["walk", "sweep"]
    design: Design | None = None
    seeds: Int | list[Int] | None = None
    walk_files: Literal["all", "summary"] = Field("all", description="what each walk keeps: all (timeseries, "
                                                  "steps, walk.rrd, filmstrip, figure) or summary (summary.json, "
                                                  "config.yaml, steps.parquet: for studies of many walks, several "
                                                  "times faster)")

    @model_validator(mode="after")
    def _check(self) -> "StudyFile":
        if not self.stages or len(set(self.stages)) != len(self.stages):
            raise ValueError("stages must list walk, sweep, floquet and/or prc, each once")
        keys = design_keys(self)
        for k in keys:
            if k == "seed":
                raise ValueError("vary the seed with 'seeds', not as a design key")
        if self.design is not None and not keys:
            raise ValueError("design has no keys")
        if self.design is not None and not isinstance(self.design, RandomDesign):
            for k, v in self.design.keys.items():
                if not v:
                    raise ValueError(f"design.keys.{k} has no values")
        if isinstance(self.seeds, int) and not 1 <= self.seeds <= 10000:
            raise ValueError("seeds: a count from 1 to 10000 (or a list of seeds)")
        if isinstance(self.seeds, list) and (not self.seeds or min(self.seeds) < 0):
            raise ValueError("seeds: a non-empty list of seeds >= 0")
        return self


def design_keys(study: StudyFile) -> list[str]:
    d = study.design
    if d is None:
        return []
    return list(d.bounds) if isinstance(d, RandomDesign) else list(d.keys)


def load_named_file(path: Path, model, what: str, shape: str):
    """A study or calibration file: YAML (no aliases) validated by ``model``, one-line errors; its ``name``
    defaults to the file's stem and a relative ``config`` is taken from the file's folder. A bundled file is
    found by name from any folder (``studies/terrain.yaml``, ``calibrate.yaml``: ``config.bundled_config``)."""
    path = bundled_config(path)
    raw = read_yaml_file(Path(path), what)
    if not isinstance(raw, dict):
        raise BipedError(f"{what} {path} must hold a mapping{shape}")
    try:
        obj = model.model_validate(raw)
    except ValidationError as err:
        raise BipedError(f"{what} {path}: " + format_validation_error(err).replace("config key", "key")) from None
    if obj.name is None:
        obj.name = Path(path).stem
    if obj.config is not None and not Path(obj.config).is_absolute():
        obj.config = str((Path(path).parent / obj.config).resolve())
    return obj


def load_study(path: Path) -> StudyFile:
    return load_named_file(path, StudyFile, "study file", " (base, stages, design, seeds)")


def split_values(raw: str) -> list[Any]:
    """``"a,b,c"`` -> three YAML values; a YAML list or mapping (``[x, y]``) is one value."""
    from .config import safe_yaml

    import yaml

    text = raw.strip()
    if text.startswith(("[", "{")):
        parts = [text]
    else:
        parts = [p for p in text.split(",")]
    out = []
    for p in parts:
        try:
            out.append(safe_yaml(p) if p.strip() else None)
        except yaml.YAMLError:
            out.append(p)
    return out


def study_from_options(sets: list[str], stages: str | None, seeds: int | None, config: Path | None) -> StudyFile:
    """The shorthand ``--stages walk,sweep --set KEY=a,b,c --set KEY2=x --seeds N``: comma lists make a grid."""
    from .config import parse_override

    base: dict[str, Any] = {}
    grid: dict[str, list[Any]] = {}
    for item in sets:
        key, _ = parse_override(item)
        vals = split_values(item.split("=", 1)[1])
        if len(vals) == 1:
            base[key] = vals[0]
        else:
            grid[key] = vals
    st = [s.strip() for s in (stages or "walk,sweep").split(",") if s.strip()]
    bad = [s for s in st if s not in STAGES]
    if bad:
        raise BipedError(f"--stages: unknown stage {bad[0]!r} ({', '.join(STAGES)})")
    try:
        return StudyFile(name="study", config=str(config) if config else None, base=base, stages=st,
                         design=GridDesign(kind="grid", keys=grid) if grid else None, seeds=seeds)
    except ValidationError as err:
        raise BipedError(format_validation_error(err).replace("config key", "study key")) from None


# --------------------------------------------------------------------------- points
@dataclass
class Point:
    index: int
    values: dict[str, Any]  # the design's keys set at this point
    seed: int
    varied: str  # one_at_a_time: the key varied here ("base" for the base point); else ""
    cfg: Config | None = None
    learn_fp: str = ""
    walk_fp: str = ""
    sweep_fp: str = ""


def _design_points(study: StudyFile) -> list[tuple[dict, str]]:
    d = study.design
    if d is None:
        return [({}, "")]
    if isinstance(d, GridDesign):
        keys = list(d.keys)
        return [(dict(zip(keys, combo)), "") for combo in itertools.product(*(d.keys[k] for k in keys))]
    if isinstance(d, OneAtATimeDesign):
        pts = [({}, "base")]
        for k, vals in d.keys.items():
            pts += [({k: v}, k) for v in vals]
        return pts
    import numpy as np

    rng = np.random.default_rng(d.seed)
    pts = []
    for _ in range(d.n):
        vals = {}
        for k, (lo, hi) in d.bounds.items():
            u = rng.random()
            v = math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))) if k in d.log else lo + u * (hi - lo)
            vals[k] = int(round(v)) if k in d.integer else float(f"{v:.6g}")
        pts.append((vals, ""))
    return pts


def seeds_of(study: StudyFile, base_seed: int) -> list[int]:
    if study.seeds is None:
        return [base_seed]
    if isinstance(study.seeds, int):
        return list(range(1, study.seeds + 1))
    return list(study.seeds)


def get_key(cfg: Config, dotted: str) -> Any:
    node: Any = cfg
    for part in dotted.split("."):
        node = getattr(node, part)
    return node


def flatten(values: dict) -> dict:
    """Dotted keys; a mapping value sets those keys of its section (``cpg: {phase_reset: false}``, ``cpg: {}``)."""
    out: dict[str, Any] = {}
    for k, v in values.items():
        if isinstance(v, dict):
            for kk, vv in flatten(v).items():
                out[f"{k}.{kk}"] = vv
        else:
            out[k] = v
    return out


def point_config(study: StudyFile, values: dict, seed: int | None, where: str) -> Config:
    v = flatten(dict(study.base))
    v.update(flatten(values))
    if seed is not None:
        v["seed"] = seed
    try:
        return load_config(study.config, [], v)
    except BipedError as exc:
        raise BipedError(f"{where}: {exc}") from None


def make_points(study: StudyFile) -> list[Point]:
    base = point_config(study, {}, None, "study base")
    pts = []
    for values, varied in _design_points(study):
        for seed in seeds_of(study, base.seed):
            p = Point(len(pts), values, seed, varied)
            shown = ", ".join(f"{k}={v}" for k, v in values.items()) or "the base"
            p.cfg = point_config(study, values, seed, f"study point {p.index} ({shown}, seed {seed})")
            pts.append(p)
    return pts


def _hash(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:16]


def study_fingerprint(study: StudyFile, points: list[Point]) -> str:
    """What the study's results depend on: its stages and every point's resolved config."""
    return _hash([STUDY_VERSION, sorted(study.stages), [[p.values, p.seed, p.varied, p.cfg.model_dump(mode="json")]
                                                        for p in points]])


# --------------------------------------------------------------------------- worker tasks (picklable, self-contained)
def walk_task(cfg_json: str, weights_json: str, keep: str = "all") -> tuple[dict, dict]:
    """A walk stage's files (bytes) and summary, computed in a worker; the caller writes them.
    ``keep``: the study's ``walk_files`` (summary: the steps table only, no recording or figures)."""
    from .walk import STEPS_FIELDS, artefacts, parquet_bytes, run_walk
    from .weights import WeightFile

    cfg = Config.model_validate_json(cfg_json)
    weights = WeightFile.model_validate_json(weights_json)
    result = run_walk(cfg, weights)
    if keep == "summary":
        return {"steps.parquet": parquet_bytes(result.steps, STEPS_FIELDS)}, result.summary
    return dict(artefacts(result)), result.summary


def sweep_figure_task(rows: list[dict]) -> bytes:
    from .plots import sweep_figure
    from .sweep import table

    return sweep_figure(table(rows))


# --------------------------------------------------------------------------- running
@dataclass
class _SweepJob:
    fp: str
    cfg: Config
    folder: Path
    store: Any
    meta: dict
    done: dict
    series: list
    t0: float = field(default_factory=time.perf_counter)
    trials_now: int = 0
    in_flight: int = 0
    plan: Any = None
    cj: str = ""
    wj: str = ""
    snap: Any = None


class StudyRunner:
    """Plans and runs one study into ``out``; ``run()`` returns the summary (and writes the table files)."""

    def __init__(self, study: StudyFile, out: Path, executor=None, workers: int = 1, progress=None,
                 label: str | None = None, echo=None, points: list[Point] | None = None):
        from .outputs import check_out

        self.study = study
        self.out = check_out(out)
        self.executor, self.workers, self.progress = executor, workers, progress
        self.label = label or f"{workers} worker process(es)"
        self.echo = echo or (lambda m: None)
        self.points = points if points is not None else make_points(study)
        self.fp = study_fingerprint(study, self.points)
        self.counts = {"walks_computed": 0, "walks_reused": 0, "sweeps_computed": 0, "sweeps_reused": 0,
                       "series_computed": 0, "trials_computed": 0, "learns_computed": 0}

    # ---------------------------------------------------------------- folder and fingerprint
    def _check_folder(self) -> None:
        from .outputs import prepare_dir, to_json, write_atomic

        prepare_dir(self.out)
        meta_path = self.out / "study.json"
        if meta_path.is_file():
            try:
                meta = json.loads(meta_path.read_text())
            except ValueError:
                raise BipedError(f"{meta_path} is corrupt; remove {self.out} or choose another --out") from None
            if meta.get("fingerprint") != self.fp:
                raise BipedError(f"{self.out} holds another study ({meta.get('name')!r}, fingerprint "
                                 f"{meta.get('fingerprint')}, now {self.fp}): its points differ; choose another "
                                 f"--out or remove {self.out}")
        else:
            allowed = {"study.json", "learn", "walks", "sweeps", "floquet", "prc", "failed", *TABLE_FILES,
                       *terrain_study.FILES}
            from .outputs import is_debris

            foreign = [p.name for p in self.out.iterdir() if p.name not in allowed and not is_debris(p.name)]
            if foreign:
                raise BipedError(f"{self.out} holds {sorted(foreign)[0]}, which is not a study's; choose another --out")
            write_atomic(meta_path, to_json({"version": STUDY_VERSION, "fingerprint": self.fp, "name": self.study.name,
                                             "study": self.study.model_dump(mode="json"),
                                             "points": len(self.points)}))

    # ---------------------------------------------------------------- learning (in this process: fast)
    def _learn(self) -> None:
        from .stages import LEARN_FILES, LEARN_SECTIONS, demo_path, is_current, learn_stage, weights_and_inputs, \
            weights_key, _stage_fp
        from .outputs import folder_lock, sha256_file
        from .sweep import fingerprint as sweep_fp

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
            _ = LEARN_SECTIONS

    @property
    def walk_files(self) -> list[str]:
        """The files a finished walk of this study holds (``StudyFile.walk_files``)."""
        from .stages import WALK_FILES, WALK_SUMMARY_FILES

        return WALK_SUMMARY_FILES if self.study.walk_files == "summary" else WALK_FILES

    def walk_dir(self, p: Point) -> Path:
        return self.out / "walks" / p.walk_fp

    def sweep_dir(self, p: Point) -> Path:
        return self.out / "sweeps" / p.sweep_fp

    def failed_path(self, p: Point) -> Path:
        return self.out / "failed" / f"{p.sweep_fp}.json"

    def _failed_fp(self, fp: str) -> Path:
        return self.out / "failed" / f"{fp}.json"

    def analysis_dir(self, kind: str, p: Point) -> Path:
        return self.out / kind / p.sweep_fp

    def _analyses(self) -> None:
        """The stability analyses of each distinct point (after its walks and sweeps): Floquet multipliers and the
        PRC (with 10% of the point's own smallest tolerated push when its sweep is a stage), on the one executor."""
        from .analyze import FLOQUET_FILES, PRC_FILES, AnalyzeConfig, floquet_stage, prc_stage
        from .stages import is_current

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
        from .outputs import folder_lock, terminate_on_signals

        t0 = time.perf_counter()
        with terminate_on_signals(), folder_lock(self.out, self.fp):
            from .outputs import clean_stale

            clean_stale(self.out)
            self._check_folder()
            self._learn()
            t_exec = time.perf_counter()
            self._execute()
            self._analyses()
            self.exec_wall_s = time.perf_counter() - t_exec
            return self._finish(time.perf_counter() - t0)

    def _execute(self) -> None:
        from concurrent.futures import FIRST_COMPLETED, wait

        from .stages import is_current
        from .sweep import Store, all_series, process_pool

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
        from .stages import SWEEP_FILES

        jobs: list[_SweepJob] = []
        for sfp, p in sweeps.items():
            if self.failed_path(p).is_file() or is_current(self.sweep_dir(p), sfp, SWEEP_FILES):
                self.counts["sweeps_reused"] += 1
                continue
            jobs.append(_SweepJob(sfp, p.cfg, self.sweep_dir(p), None, {}, {}, all_series(p.cfg)))
        self.n_series_total = sum(len(all_series(p.cfg)) for p in sweeps.values())
        self.n_series_done = self.n_series_total - sum(len(j.series) for j in jobs)
        self.n_units_total = len(walks) + len(sweeps)
        self.n_units_done = self.n_units_total - len(todo_walks) - len(jobs)
        self._report_progress()
        if not todo_walks and not jobs:
            return
        own = self.executor is None
        ex = process_pool(self.workers) if own else self.executor
        pending: dict = {}
        finished = False
        import contextlib

        locks = contextlib.ExitStack()
        try:
            for j in jobs:  # the stores: open (resume), each under its folder's lock while this runs
                from .outputs import folder_lock

                locks.enter_context(folder_lock(j.folder, j.fp))
                j.store = Store(j.folder)
                j.meta = j.store.open(j.fp)
                j.done = j.store.done()
                j.series = [s for s in j.series if s.key not in j.done]
                self.n_series_done = self.n_series_total - sum(len(jj.series) for jj in jobs)
                if not j.series:
                    self._submit_figure(ex, pending, j)
                else:
                    wj = self._weights_json(j.cfg)
                    pending[ex.submit(_snapshot, j.cfg.model_dump_json(), wj)] = ("snapshot", j)
            for p in todo_walks:
                pending[ex.submit(walk_task, p.cfg.model_dump_json(), self._weights_json(p.cfg),
                                  self.study.walk_files)] = ("walk", p)
            while pending:
                done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
                for fut in done:
                    kind, obj = pending.pop(fut)
                    self._handle(ex, pending, kind, obj, fut)
            finished = True
        finally:
            from .sweep import release

            release(ex, list(pending), own, finished)
            locks.close()

    def _weights_json(self, cfg: Config) -> str:
        from .outputs import sha256_file
        from .stages import _stage_fp, demo_path

        return self.weights[_stage_fp("learn", cfg, {"demo": sha256_file(demo_path(cfg))})][3]

    def _inputs(self, cfg: Config) -> dict:
        from .outputs import sha256_file
        from .stages import _stage_fp, demo_path

        return self.weights[_stage_fp("learn", cfg, {"demo": sha256_file(demo_path(cfg))})][1]

    def _submit_figure(self, ex, pending, j: _SweepJob) -> None:
        pending[ex.submit(sweep_figure_task, list(j.done.values()))] = ("figure", j)

    def _report_progress(self) -> None:
        if self.progress is not None:
            self.progress(self.n_units_done, self.n_units_total, self.n_series_done, self.n_series_total,
                          self.counts["trials_computed"])

    def _handle(self, ex, pending, kind: str, obj, fut) -> None:
        from .outputs import provenance, stage_guard, to_json, write_atomic, write_set
        from .config import config_to_yaml
        from .stages import SWEEP_FILES, SWEEP_STORE, STAGE_FILE, WALK_KNOWN, _with_record
        from .sweep import run_series, sweep_summary, table

        if kind == "walk":
            files, summary = fut.result()
            p = obj
            summary["provenance"] = provenance(self._inputs(p.cfg))
            files = dict(files)
            files.update({"summary.json": to_json(summary), "config.yaml": config_to_yaml(p.cfg)})
            with stage_guard(self.walk_dir(p), p.walk_fp, expect=self.walk_files):
                write_set(self.walk_dir(p), _with_record(files, p.walk_fp), known=WALK_KNOWN)
            self.counts["walks_computed"] += 1
            self.n_units_done += 1
        elif kind == "snapshot":
            j = obj
            try:
                res = fut.result()
            except BipedError as exc:  # fell during the warm-up: the point has no sweep (recorded, not retried)
                self._failed_fp(j.fp).parent.mkdir(parents=True, exist_ok=True)
                write_atomic(self._failed_fp(j.fp), to_json({"fingerprint": j.fp, "stage": "sweep", "reason": str(exc)}))
                self.counts["sweeps_computed"] += 1
                self.n_units_done += 1
                self.n_series_done += len(j.series)
                self._report_progress()
                return
            j.meta["unpushed_survives"] = res["unpushed_survives"]
            j.meta["warmup"] = res["warmup"]
            j.store.update_meta(j.meta)
            from .sweep import SeriesPlan

            j.cj, j.wj, j.snap = j.cfg.model_dump_json(), self._weights_json(j.cfg), res["snap"]
            j.plan = SeriesPlan(j.cfg, j.done)  # scan: every series now; neighbour: chains along the phases
            for s, h in j.plan.ready():
                pending[ex.submit(run_series, j.cj, j.wj, j.snap, s, h)] = ("series", j)
                j.in_flight += 1
        elif kind == "series":
            j = obj
            row = fut.result()
            j.store.commit(row)
            j.done[row["key"]] = row
            j.trials_now += row["n_trials"]
            j.in_flight -= 1
            self.counts["series_computed"] += 1
            self.counts["trials_computed"] += row["n_trials"]
            self.n_series_done += 1
            for s, h in j.plan.finished(row):
                pending[ex.submit(run_series, j.cj, j.wj, j.snap, s, h)] = ("series", j)
                j.in_flight += 1
            if j.in_flight == 0 and j.plan.remaining == 0:
                self._submit_figure(ex, pending, j)
        elif kind == "figure":
            j = obj
            png = fut.result()
            rows = list(j.done.values())
            df = table(rows)
            s = sweep_summary(j.cfg, rows, df, j.meta, trials_run=j.trials_now,
                              wall_time_s=time.perf_counter() - j.t0, trial_wall_time_s=time.perf_counter() - j.t0)
            s["workers"] = self.label
            s["provenance"] = provenance(self._inputs(j.cfg))
            from .sweep import parquet_bytes

            with stage_guard(j.folder, j.fp, expect=SWEEP_FILES):
                write_set(j.folder, _with_record({"summary.json": to_json(s), "config.yaml": config_to_yaml(j.cfg),
                                                  "sweep.parquet": parquet_bytes(df), "sweep.png": png}, j.fp),
                          keep=SWEEP_STORE, known=SWEEP_FILES + [STAGE_FILE])
            self.counts["sweeps_computed"] += 1
            self.n_units_done += 1
        self._report_progress()

    # ---------------------------------------------------------------- the table
    def _finish(self, wall: float) -> dict:
        from .outputs import to_json, write_atomic
        from .sweep import parquet_bytes

        df = self.table()
        write_atomic(self.out / "study.parquet", parquet_bytes(df))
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
        import numpy as np

        keys = design_keys(self.study)
        d = df["D"].to_numpy(float)
        best = int(np.nanargmin(d)) if np.isfinite(d).any() else None
        out = {
            "study": self.study.name, "description": self.study.description, "fingerprint": self.fp,
            "stages": self.study.stages, "design": None if self.study.design is None else self.study.design.kind,
            "keys": keys, "seeds": sorted(set(p.seed for p in self.points)), "points": len(self.points),
            "unique": {"learns": len(self.weights), "walks": len({p.walk_fp for p in self.points}) if "walk" in self.study.stages else 0,
                       "sweeps": len({p.sweep_fp for p in self.points}) if "sweep" in self.study.stages else 0},
            "computed_now": dict(self.counts),
            "wall_time_s": wall, "execute_wall_time_s": getattr(self, "exec_wall_s", 0.0), "workers": self.label,
            "fell": int(df["fell"].fillna(False).astype(bool).sum()) if "fell" in df else None,
            "sweep_failed": int((~df["sweep_ok"].fillna(True).astype(bool)).sum()) if "sweep_ok" in df else 0,
            "best_point": None if best is None else {"point": best, "D": float(d[best]),
                                                     "values": self.points[best].values,
                                                     "seed": self.points[best].seed},
            "metrics": {m: _stats(df[m]) for m in METRICS if m in df},
        }
        if isinstance(self.study.design, OneAtATimeDesign):
            out["effects"] = effects(df, keys)
        return out


def _snapshot(cfg_json: str, weights_json: str) -> dict:
    from .sweep import snapshot_task

    return snapshot_task(cfg_json, weights_json)


def _stats(col) -> dict:
    import numpy as np

    v = np.asarray(col.to_numpy(float, na_value=np.nan), dtype=float)
    ok = v[np.isfinite(v)]
    if not ok.size:
        return {"n": 0}
    return {"n": int(ok.size), "mean": float(ok.mean()), "std": float(ok.std(ddof=1)) if ok.size > 1 else 0.0,
            "min": float(ok.min()), "max": float(ok.max())}


# --------------------------------------------------------------------------- rows
WALK_METRICS = ["fell", "fall_time_s", "step_period_s", "step_period_cv", "omega_final_rad_s", "mean_speed_m_s"]
PUSH = [("phase_reset", "forward", "fwd_reset"), ("phase_reset", "backward", "bwd_reset"),
        ("no_phase_reset", "forward", "fwd_no_reset"), ("no_phase_reset", "backward", "bwd_no_reset")]
PUSH_METRICS = [f"{n}_{m}" for _, _, n in PUSH for m in ("max_n", "max_phase_rad", "min_n", "min_phase_rad")]
METRICS = (WALK_METRICS + ["warmup_omega_rad_s", "warmup_step_period_s"] + PUSH_METRICS +
           ["fwd_no_reset_at_1.1_n", "D"])
PLOTTED = ["step_period_s", "omega_final_rad_s", "mean_speed_m_s", "fwd_reset_max_n", "fwd_reset_min_n",
           "bwd_reset_max_n", "bwd_reset_min_n", "fwd_no_reset_at_1.1_n", "D",
           "max_abs_lambda_phase_reset", "max_abs_lambda_no_phase_reset"]


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def point_row(p: Point, walk: dict | None, sweep: dict | None, sweep_df, failed: dict | None, keys) -> dict:
    """One row of study.parquet from a point's stage outputs."""
    from . import score as sc

    nan = float("nan")
    row: dict[str, Any] = {"point": p.index, "varied": p.varied}
    for k in keys:
        v = get_key(p.cfg, k)
        # a section-valued key (terrain: {kind: slope, ...}): the design's value as JSON text
        row[k] = json.dumps(p.values.get(k, {}), sort_keys=True) if not isinstance(v, (int, float, str, bool)) \
            and v is not None else v
    row["seed"] = p.seed
    row["walk_fp"], row["sweep_fp"] = p.walk_fp, p.sweep_fp
    for m in WALK_METRICS:
        v = (walk or {}).get(m)
        row[m] = (None if walk is None else bool(v)) if m == "fell" else (nan if v is None else float(v))
    row["crossed_feature"] = (walk or {}).get("crossed_feature")  # None without a terrain feature
    warm = (sweep or {}).get("warmup") or {}
    row["sweep_ok"] = None if sweep is None and failed is None else failed is None
    row["sweep_failure"] = (failed or {}).get("reason", "")
    row["warmup_omega_rad_s"] = float(warm.get("omega_rad_s") or nan)
    row["warmup_step_period_s"] = float(warm.get("step_period_s") or nan)
    res = (sweep or {}).get("results") or {}
    for cond, d, name in PUSH:
        r = res.get(f"{cond}.{d}") or {}
        for m, src in (("max_n", "max_force_n"), ("min_n", "min_force_n")):
            row[f"{name}_{m}"] = float(r[src]) if r.get(src) is not None else nan
            ph = r.get(src.replace("force_n", "at_phase_rad")) or []
            row[f"{name}_{m.replace('_n', '_phase_rad')}"] = float(ph[0]) if ph else nan
    nums = sc.numbers(walk, sweep_df, warm or None)
    row["fwd_no_reset_at_1.1_n"] = nums["fwd_no_reset_at_1.1_n"] if nums["fwd_no_reset_at_1.1_n"] is not None else nan
    floor = p.cfg.sweep.resolution_n
    s = sc.score(nums, floor_n=floor)
    row["D"] = nan if s["D"] is None else s["D"]
    row["D_complete"] = s["complete"]
    for k, t in s["terms"].items():
        row[f"term_{k}"] = nan if t is None else t
    return row


def analysis_metrics(out: Path, study: StudyFile, p: Point) -> dict:
    """max |lambda| per condition (floquet) and the mean asymptotic phase shifts (prc) of a point, where run."""
    nan = float("nan")
    row: dict[str, Any] = {}
    if "floquet" in study.stages:
        fq = _read_json(out / "floquet" / p.sweep_fp / "floquet.json") or {}
        for cond in ("phase_reset", "no_phase_reset"):
            v = ((fq.get("conditions") or {}).get(cond) or {}).get("max_abs")
            row[f"max_abs_lambda_{cond}"] = nan if v is None else float(v)
    if "prc" in study.stages:
        prc = _read_json(out / "prc" / p.sweep_fp / "prc.json") or {}
        for cond in ("phase_reset", "no_phase_reset"):
            for d in ("forward", "backward"):
                v = (((prc.get("conditions") or {}).get(cond) or {}).get(d) or {}).get("mean_phase_shift_rad")
                row[f"prc_mean_shift_{d}_{cond}_rad"] = nan if v is None else float(v)
    return row


def study_table(out: Path, study: StudyFile, points: list[Point]):
    import pandas as pd

    keys = design_keys(study)
    rows = []
    for p in points:
        walk = _read_json(out / "walks" / p.walk_fp / "summary.json") if "walk" in study.stages else None
        sweep = sweep_df = failed = None
        if "sweep" in study.stages:
            failed = _read_json(out / "failed" / f"{p.sweep_fp}.json")
            if failed is None:
                sweep = _read_json(out / "sweeps" / p.sweep_fp / "summary.json")
                try:
                    sweep_df = pd.read_parquet(out / "sweeps" / p.sweep_fp / "sweep.parquet")
                except (OSError, ValueError):
                    sweep_df = None
        rows.append(point_row(p, walk, sweep, sweep_df, failed, keys) | analysis_metrics(out, study, p))
    df = pd.DataFrame(rows)
    for c in ("fell", "sweep_ok", "crossed_feature"):
        df[c] = df[c].astype("boolean")
    df["varied"] = df["varied"].astype(str)
    return df


def effects(df, keys) -> dict:
    """One at a time: for each key, each metric's range over the key's values, relative to the base point."""
    import numpy as np

    base = df[df["varied"] == "base"]
    out = {}
    for k in keys:
        sel = df[df["varied"] == k]
        out[k] = {}
        for m in (m for m in PLOTTED if m in df):
            b = float(np.nanmean(base[m].to_numpy(float))) if len(base) else float("nan")
            v = sel[m].to_numpy(float)
            out[k][m] = {"values": sel[k].tolist(), "metric": [None if not np.isfinite(x) else float(x) for x in v],
                         "base": None if not np.isfinite(b) else b}
    return out


# --------------------------------------------------------------------------- figures
def _numeric(vals) -> bool:
    try:
        [float(v) for v in vals]
        return not any(isinstance(v, bool) for v in vals)
    except (TypeError, ValueError):
        return False


def study_figure(df, study: StudyFile, keys: list[str]) -> bytes:
    """Each metric against each varied key (mean and spread over seeds); a heat map per metric for a 2-D grid."""
    import matplotlib

    matplotlib.use("Agg")
    import io

    import matplotlib.pyplot as plt
    import numpy as np

    metrics = [m for m in PLOTTED if m in df]
    grid2 = isinstance(study.design, GridDesign) and len(keys) == 2
    if not keys:  # seeds only: the spread of every metric
        fig, axs = plt.subplots(1, len(metrics), figsize=(2.2 * len(metrics), 3), squeeze=False)
        for a, m in zip(axs[0], metrics):
            v = df[m].to_numpy(float)
            a.plot(np.zeros_like(v) + np.random.default_rng(0).uniform(-0.2, 0.2, v.size), v, "o", ms=4)
            a.set_title(m, fontsize=8)
            a.set_xticks([])
        fig.suptitle(f"{study.name}: {len(df)} points (seeds {sorted(df['seed'].unique().tolist())[:5]}...)")
    elif grid2:
        k1, k2 = keys
        v1 = list(dict.fromkeys(df[k1].tolist()))
        v2 = list(dict.fromkeys(df[k2].tolist()))
        ncol = 3
        nrow = math.ceil(len(metrics) / ncol)
        fig, axs = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.4 * nrow), squeeze=False)
        for a, m in zip(axs.flat, metrics):
            z = np.full((len(v2), len(v1)), np.nan)
            for i, a1 in enumerate(v1):
                for j, a2 in enumerate(v2):
                    sel = df[(df[k1] == a1) & (df[k2] == a2)][m].to_numpy(float)
                    if np.isfinite(sel).any():
                        z[j, i] = np.nanmean(sel)
            im = a.imshow(z, origin="lower", aspect="auto", cmap="viridis")
            a.set_xticks(range(len(v1)), [f"{x:g}" if _numeric([x]) else str(x) for x in v1], fontsize=7)
            a.set_yticks(range(len(v2)), [f"{x:g}" if _numeric([x]) else str(x) for x in v2], fontsize=7)
            a.set_xlabel(k1, fontsize=7)
            a.set_ylabel(k2, fontsize=7)
            a.set_title(m, fontsize=8)
            for i in range(len(v1)):
                for j in range(len(v2)):
                    if np.isfinite(z[j, i]):
                        a.text(i, j, f"{z[j, i]:.3g}", ha="center", va="center", fontsize=6, color="w")
            fig.colorbar(im, ax=a, shrink=0.8)
        for a in list(axs.flat)[len(metrics):]:
            a.axis("off")
        fig.suptitle(f"{study.name}: grid {k1} x {k2} (mean over seeds)")
    else:
        oat = isinstance(study.design, OneAtATimeDesign)
        fig, axs = plt.subplots(len(metrics), len(keys), figsize=(2.8 * len(keys) + 1, 1.9 * len(metrics)),
                                squeeze=False)
        base = df[df["varied"] == "base"] if oat else None
        for c, k in enumerate(keys):
            sel = df[df["varied"].isin([k, "base"])] if oat else df
            xs_all = sel[k].tolist()
            numeric = _numeric(xs_all)
            for r, m in enumerate(metrics):
                a = axs[r, c]
                groups: dict = {}
                for x, y in zip(xs_all, sel[m].to_numpy(float)):
                    groups.setdefault(x, []).append(y)
                xs = sorted(groups, key=lambda v: float(v) if numeric else str(v))
                mean = [np.nanmean(groups[x]) if np.isfinite(groups[x]).any() else np.nan for x in xs]
                sd = [np.nanstd(groups[x]) if np.isfinite(groups[x]).sum() > 1 else 0.0 for x in xs]
                xp = [float(x) for x in xs] if numeric else list(range(len(xs)))
                if isinstance(study.design, RandomDesign):
                    a.plot([float(x) for x in xs_all], sel[m].to_numpy(float), "o", ms=3)
                else:
                    a.errorbar(xp, mean, yerr=sd, fmt="o-", ms=3, lw=1, capsize=2)
                if oat and base is not None and len(base):
                    bx = base[k].tolist()[0]
                    by = np.nanmean(base[m].to_numpy(float)) if np.isfinite(base[m].to_numpy(float)).any() else np.nan
                    a.plot([float(bx) if numeric else xs.index(bx) if bx in xs else 0], [by], "s", color="k", ms=5)
                if not numeric:
                    a.set_xticks(xp, [str(x) for x in xs], fontsize=6)
                a.tick_params(labelsize=6)
                if r == len(metrics) - 1:
                    a.set_xlabel(k, fontsize=7)
                if c == 0:
                    a.set_ylabel(m, fontsize=7)
        fig.suptitle(f"{study.name}: each metric against each varied key"
                     + (" (black square: the base point)" if oat else ""), fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()


# --------------------------------------------------------------------------- the report's section
def find_results(results_dir: Path, name: str) -> list[Path]:
    """Folders under ``results_dir`` holding ``name`` (study.parquet / calibration.parquet), hidden ones skipped."""
    out = []
    for p in sorted(Path(results_dir).rglob(name)):
        rel = p.relative_to(results_dir)
        if any(part.startswith(".") for part in rel.parts):
            continue
        out.append(p.parent)
    return out


def assumptions_figure(df, keys: list[str]) -> bytes:
    """For each paper number: a bar chart of ln(value / base value) at the lowest and highest value of each key."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from . import score as sc

    cols = [("step_period_s", "step_period_s"), ("omega_final_rad_s", "omega_rad_s"),
            ("fwd_reset_max_n", "fwd_reset_max_n"), ("fwd_reset_min_n", "fwd_reset_min_n"),
            ("bwd_reset_max_n", "bwd_reset_max_n"), ("bwd_reset_min_n", "bwd_reset_min_n"),
            ("fwd_no_reset_at_1.1_n", "fwd_no_reset_at_1.1_n")]
    base = df[df["varied"] == "base"]
    fig, axs = plt.subplots(1, len(cols), figsize=(3.0 * len(cols), 0.35 * len(keys) * 2 + 1.8), sharey=True)
    for a, (col, key) in zip(axs, cols):
        b = abs(float(np.nanmean(base[col].to_numpy(float)))) if len(base) else np.nan
        y = np.arange(len(keys))
        lo_v, hi_v, labels = [], [], []
        for k in keys:
            sel = df[df["varied"] == k].sort_values(k)
            v = np.abs(sel[col].to_numpy(float))
            lo_v.append(np.log(v[0] / b) if v.size and b > 0 and v[0] > 0 else np.nan)
            hi_v.append(np.log(v[-1] / b) if v.size and b > 0 and v[-1] > 0 else np.nan)
            xs = sel[k].tolist()
            labels.append(f"{k.split('.')[-1]} {xs[0]:g}..{xs[-1]:g}" if xs and _numeric(xs) else k)
        a.barh(y - 0.2, lo_v, 0.4, color="tab:blue", label="lowest value")
        a.barh(y + 0.2, hi_v, 0.4, color="tab:red", label="highest value")
        paper = sc.PAPER[key]
        if b > 0:
            a.axvline(math.log(paper / b), color="k", ls="--", lw=1, label="paper")
        a.axvline(0, color="0.5", lw=0.6)
        a.set_title(f"{sc.SHORT[key]} (base {b:.3g})", fontsize=8)
        a.set_yticks(y, labels, fontsize=7)
        a.tick_params(axis="x", labelsize=7)
        a.set_xlabel("ln(value / base)", fontsize=7)
    axs[0].legend(fontsize=6, loc="lower left")
    fig.suptitle("What the silent assumptions do: each paper number's change when one assumption moves "
                 "(dashed: where the paper's value is)", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()


def report_section(results_dir: Path) -> tuple[str, dict[str, bytes]]:
    """HTML of the section "What the silent assumptions do" and its figures (name -> PNG bytes).

    Takes every study (a folder with study.parquet) and calibration (calibration.parquet)
    under ``results_dir``; the HTML refers to the figures by name (``<img src="NAME">``),
    the report embeds or writes them. Empty HTML when there is neither.
    """
    import html

    import pandas as pd

    figs: dict[str, bytes] = {}
    parts: list[str] = []
    for folder in find_results(results_dir, "study.parquet"):
        if (folder / "terrain_table.json").is_file():
            continue  # a terrain study: the report's "Terrain (Section 6)" shows it (terrain_study.report_section)
        try:
            df = pd.read_parquet(folder / "study.parquet")
            summ = json.loads((folder / "summary.json").read_text())
        except (OSError, ValueError):
            parts.append(f"<p>study {html.escape(str(folder))}: unreadable, skipped</p>")
            continue
        rel = folder.relative_to(results_dir).as_posix() or "."
        stem = rel.replace("/", "_").strip(".") or "study"
        name = f"study_{stem}.png"
        keys = summ.get("keys") or []
        if summ.get("design") == "one_at_a_time" and keys:
            figs[f"assumptions_{stem}.png"] = assumptions_figure(df, keys)
            parts.append(f"<h3>{html.escape(summ.get('study', rel))} ({html.escape(rel)}): one assumption at a time"
                         f"</h3><p>{html.escape(summ.get('description', ''))}. Bars: ln(value / base value) at the "
                         f"lowest and the highest value tried; the push numbers' phases are phi_ref.</p>"
                         f'<img src="assumptions_{stem}.png" style="max-width:100%">')
        if (folder / "study.png").is_file():
            figs[name] = (folder / "study.png").read_bytes()
            parts.append(f"<h4>{html.escape(summ.get('study', rel))}: every metric against every key</h4>"
                         f'<img src="{name}" style="max-width:100%">')
        cols = [c for c in ["point", "varied", *keys, "seed", "fell", "step_period_s", "omega_final_rad_s",
                            "fwd_reset_max_n", "fwd_reset_min_n", "bwd_reset_max_n", "bwd_reset_min_n",
                            "fwd_no_reset_at_1.1_n", "D"] if c in df]
        parts.append(df[cols].to_html(index=False, float_format=lambda x: f"{x:.3g}", na_rep="-", border=0))
    for folder in find_results(results_dir, "calibration.parquet"):
        from .calibrate import report_table

        try:
            h, f = report_table(folder, results_dir)
        except (OSError, ValueError, KeyError) as exc:
            parts.append(f"<p>calibration {html.escape(str(folder))}: unreadable ({html.escape(str(exc))}), skipped</p>")
            continue
        parts.append(h)
        figs.update(f)
    if not parts:
        return "", {}
    return "<h2>What the silent assumptions do</h2>\n" + "\n".join(parts), figs
