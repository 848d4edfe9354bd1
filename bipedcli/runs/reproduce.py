"""``biped reproduce``: the paper's Section 5 as one chain of stages, each in its own folder under OUT.

learn -> (walks with K = 0.2, 0.5, 0.8 (Fig. 5) | push sweep, then the stumble sweep | Floquet multipliers)
-> PRC -> GSN -> report. A stage whose config and inputs are unchanged since it last ran (its stage record,
``runs.records``) is not recomputed. The walks, the sweep and the Floquet analysis need only the
weights and run side by side; the PRC needs the sweep's push size and reuses the Floquet
analysis's fixed points. Everything shares ONE process pool (the walks, the sweep's series, the
analyses' forks): workers start once, not once per stage. Workers compute, this process writes.

``only`` / ``skip`` choose stages (``STAGES``); a stage needs the folders of those before it,
which must then be there already (a clear error otherwise).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import threading
import time
from pathlib import Path

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.score import describe, results_score
from bipedcli.experiments.stability.floquet import FLOQUET_FILES
from bipedcli.experiments.stability.options import AnalyzeConfig
from bipedcli.experiments.stability.prc import GSN_FILES, PRC_FILES, push_force
from bipedcli.experiments.stumble import fingerprint as stumble_fingerprint
from bipedcli.experiments.sweep import fingerprint as sweep_fingerprint
from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import read_text
from bipedcli.infra.outputs import (
    check_out,
    folder_lock,
    refuse_links,
    sha256_file,
    stage_guard,
    terminate_on_signals,
)
from bipedcli.infra.jobs import Inline, Session, run_map
from bipedcli.infra.pool import release, started_pool
from bipedcli.runs.analyses import (
    analysis_fingerprint,
    floquet_stage,
    gsn_stage,
    prc_stage,
)
from bipedcli.robot.model import dump_with_model
from bipedcli.runs.plan import STAGES, WORKER_MODULES, uses_pool
from bipedcli.runs.records import is_current
from bipedcli.runs.stumble_stage import STUMBLE_FILES, stumble_stage
from bipedcli.runs.stages import (
    LEARN_FILES,
    SWEEP_FILES,
    WALK_FILES,
    _stage_fp,
    demo_path,
    learn_stage,
    report_stage,
    sweep_stage,
    walk_task,
    weights_and_inputs,
    weights_key,
    write_walk,
)
from bipedcli.settings.config import Config

GAINS = (0.2, 0.5, 0.8)  # the paper's K of Fig. 5
FULL = ["sim.duration_s=150"]  # K = 0.2 needs about 250 steps to converge
#: --quick: 40 s walks, a 0.5 rad push grid searched to 0.25 N, the stumble on that grid scanned in 2 N steps and
#: searched to 0.25 N, and cheaper analyses (below)
QUICK = ["sim.duration_s=40", "sweep.phase_step_rad=0.5", "sweep.resolution_n=0.25", "stumble.coarse_step_n=2",
         "stumble.resolution_n=0.25"]
#: the analyses' settings under --quick: the PRC on a 1 rad grid over 8 strides, Newton to 1e-8, the Jacobian at
#: eps only (not its check at eps2), the PRC's pushes without their half-force twins (no linearity check), the
#: walk check averaged over 4 starts instead of 16 (its standard error about twice as large: decay_se, resolved)
QUICK_ANALYZE = {"prc_phase_step_rad": 1.0, "prc_strides": 8, "newton_tol": 1e-8, "selfcheck_strides": 3,
                 "check_eps2": False, "prc_half_push": False, "walk_check_starts": 4}


def walk_runs(cfg: Config) -> list[tuple[str, str, Config]]:
    """The walks of ``reproduce`` as (label, folder, config): one per K = 0.2, 0.5, 0.8 (Fig. 5), or, with the
    annealed gain K = K0/n (the paper's hardware settings, Section 6), the one walk."""
    if cfg.cpg.anneal:
        return [(f"K={cfg.cpg.anneal_k0:g}/n", "walk_anneal", cfg)]
    runs = []
    for k in GAINS:
        ck = cfg.model_copy(deep=True)
        ck.cpg.adaptation_gain = k
        runs.append((f"K={k:g}", f"walk_K{k:g}", ck))
    return runs


def _learn_warnings(learn_dir: Path) -> list[str]:
    """The learn stage's warnings (a joint outside its walking range: a sign mistake?), from its summary."""
    try:
        s = json.loads(read_text(learn_dir / "summary.json"))
    except (OSError, ValueError):
        return []
    return [str(w) for w in s.get("warnings") or []] if isinstance(s, dict) else []


class _NotComputed(Exception):
    """A sweep or stability analysis that could not be computed (its one-line reason)."""


class _Chain:
    """One reproduce run: where it writes, what it did, the shared pool."""

    def __init__(self, cfg: Config, out: Path, workers: int, stages: list[str], echo, analyze: AnalyzeConfig,
                 pool=None):
        self.cfg, self.out, self.workers, self.stages, self.echo = cfg, out, workers, stages, echo
        self.acfg = analyze
        self.done: dict[str, str] = {}
        self._pool = pool
        self._closed = False

    @property
    def pool(self):
        if self._pool is None:
            if self._closed:
                raise BipedError("stopped: another stage failed")
            self._pool = started_pool(self.workers, WORKER_MODULES)
        return self._pool

    def close(self, ok: bool) -> None:
        pool, self._pool, self._closed = self._pool, None, True
        if pool is not None:
            release(pool, [], True, ok)

    def optional(self, name: str, folder: Path, fp: str, required: list[str], fn) -> None:
        """The push sweep or a stability analysis: as ``run``, but one that cannot be computed for this gait (a
        robot that falls in the sweep's warm-up, a stride map its Jacobian does not predict) is said and left to
        the report, which lists it as missing, instead of ending the chain."""
        def guarded(stage_fp: str) -> None:
            try:
                fn(stage_fp)
            except BipedError as exc:  # the analysis's own failure (not a refused --out or lock: those end the chain)
                raise _NotComputed(str(exc)) from None

        try:
            self.run(name, folder, fp, required, guarded)
        except _NotComputed as exc:
            self._say(name, f"not computed: {exc}", folder)

    def run(self, name: str, folder: Path, fp: str, required: list[str], fn) -> None:
        """A stage, unless its folder holds its current result."""
        check_out(folder, expect=required)
        with folder_lock(folder, fp):  # the check and the run under one lock
            if is_current(folder, fp, required):
                self._say(name, "up to date", folder)
                return
            t0 = time.perf_counter()
            fn(fp)
        self._say(name, f"computed in {time.perf_counter() - t0:.1f} s", folder)

    def _say(self, name: str, what: str, folder: Path) -> None:
        self.done[name] = what
        self.echo(f"{name:<10} {what} ({folder})")

    def need(self, folder: Path, what: str) -> None:
        if not folder.is_dir():
            raise BipedError(f"{folder} holds no {what} (run that stage first, or leave it in --only)")

    # ---------------------------------------------------------------- the stages
    def learn(self) -> tuple[WeightFile, dict]:
        cfg, learn_dir = self.cfg, self.out / "learn"
        if "learn" in self.stages:
            self.run("learn", learn_dir, _stage_fp("learn", cfg, {"demo": sha256_file(demo_path(cfg))}), LEARN_FILES,
                     lambda fp: learn_stage(cfg, learn_dir, stage_fp=fp))
        else:
            self.need(learn_dir, "weights.json")
        for line in _learn_warnings(learn_dir):
            self.echo(f"warning  {line}")
        return weights_and_inputs(learn_dir / "weights.json", cfg)

    def walks(self, weights: WeightFile, inputs: dict) -> None:
        """The walks side by side on the pool; each is written (as a set, under its lock) as it finishes."""
        wsha = weights_key(weights)  # the numbers, not the file: a re-learned identical weight file keeps the walks
        todo = []
        for label, folder_name, ck in walk_runs(self.cfg):
            folder, fp = self.out / folder_name, _stage_fp("walk", ck, {"weights": wsha})
            check_out(folder, expect=WALK_FILES)
            with folder_lock(folder, fp):
                if is_current(folder, fp, WALK_FILES):
                    self._say(f"walk {label}", "up to date", folder)
                    continue
            todo.append((label, folder, fp, ck))
        t0 = time.perf_counter()

        def written(k: int, value) -> None:  # each walk written (as a set, under its lock) as it arrives
            label, folder, fp, ck = todo[k]
            files, summary = value
            with stage_guard(folder, fp, expect=WALK_FILES):
                write_walk(ck, inputs, folder, files, summary, fp)
            self._say(f"walk {label}", f"computed in {time.perf_counter() - t0:.1f} s", folder)

        calls = [(ck.model_dump_json(), weights.model_dump_json(), "report") for _, _, _, ck in todo]
        with Session(self.pool if len(todo) > 1 else Inline()) as session:  # one walk: in this thread
            run_map(walk_task, calls, session, each=written)

    def sweep(self, weights: WeightFile, inputs: dict) -> Path:
        cfg, sweep_dir = self.cfg, self.out / "sweep"
        if "sweep" in self.stages:
            self.optional("sweep", sweep_dir, sweep_fingerprint(cfg, weights), SWEEP_FILES,
                     lambda fp: sweep_stage(cfg, weights, inputs, sweep_dir, executor=self.pool,
                                            label=f"{self.workers} worker process(es)", stage_fp=fp,
                                            in_flight=2 * self.workers))  # the Floquet analysis's batches interleave
        return sweep_dir

    def stumble(self, weights: WeightFile, inputs: dict, sweep_job: "_Job") -> None:
        """The stumble sweep (after the push sweep's job: its curves are drawn beside the stumble's)."""
        sweep_job.join()
        cfg, folder = self.cfg, self.out / "stumble"
        self.optional("stumble", folder, stumble_fingerprint(cfg, weights), STUMBLE_FILES,
                      lambda fp: stumble_stage(cfg, weights, inputs, folder, executor=self.pool,
                                               label=f"{self.workers} worker process(es)", stage_fp=fp,
                                               in_flight=2 * self.workers, push_dir=self.out / "sweep"))

    def floquet(self, weights: WeightFile) -> None:
        """Floquet multipliers of both conditions (their fixed points are kept for the PRC)."""
        if "floquet" in self.stages:
            fq_dir = self.out / "floquet"
            self.optional("floquet", fq_dir, analysis_fingerprint("floquet", self.cfg, weights, self.acfg),
                          FLOQUET_FILES, lambda fp: floquet_stage(self.cfg, weights, fq_dir, executor=self.pool,
                                                                  acfg=self.acfg, stage_fp=fp))

    def responses(self, weights: WeightFile, sweep_dir: Path) -> None:
        """The PRC on the sweep's grid with 10% of its smallest tolerated push (the default force without a
        finished sweep), then the GSN from the PRC's pushes."""
        cfg, out, acfg = self.cfg, self.out, self.acfg
        prc_dir, gsn_dir = out / "prc", out / "gsn"
        if "prc" not in self.stages and "gsn" not in self.stages:
            return  # skipped stages' checks (the PRC's push size) do not run either
        swept = sweep_dir if (sweep_dir / "summary.json").is_file() else None
        try:
            force, _ = push_force(acfg, swept)
        except BipedError as exc:  # a sweep whose smallest tolerated push is 0 N: said, and the report still built
            for name, folder in (("prc", prc_dir), ("gsn", gsn_dir)):
                if name in self.stages:
                    self._say(name, f"not computed: {exc}", folder)
            return
        if "prc" in self.stages:
            self.optional("prc", prc_dir, analysis_fingerprint("prc", cfg, weights, acfg, force), PRC_FILES,
                     lambda fp: prc_stage(cfg, weights, prc_dir, executor=self.pool, acfg=acfg, sweep_dir=swept,
                                          stage_fp=fp))
        if "gsn" in self.stages:
            reuse = prc_dir if (prc_dir / "prc.json").is_file() else None
            self.optional("gsn", gsn_dir, analysis_fingerprint("gsn", cfg, weights, acfg, force), GSN_FILES,
                     lambda fp: gsn_stage(cfg, weights, gsn_dir, executor=self.pool, acfg=acfg, sweep_dir=swept,
                                          prc_dir=reuse, stage_fp=fp))

    def middle(self, weights: WeightFile, inputs: dict) -> None:
        """The walks, the sweep and the Floquet analysis side by side (each its own thread here, their work on
        the one pool: both cores stay busy), then the PRC and GSN (they need the sweep's push size). The first
        stage to fail (or Ctrl-C) stops the pool and is what is raised; the other stages' threads are daemons
        left waiting on the stopped pool (the command ends without them)."""
        _ = self.pool  # made here, before the threads: one pool
        jobs = [_Job(self.walks, weights, inputs)] if "walk" in self.stages else []
        sweep = _Job(self.sweep, weights, inputs)
        jobs += [sweep, _Job(self.floquet, weights)]
        if "stumble" in self.stages:
            jobs.append(_Job(self.stumble, weights, inputs, sweep))
        try:
            while True:  # short joins: Ctrl-C reaches this thread, and the first failure ends the wait
                failed = next((j for j in jobs if not j.is_alive() and j.error is not None), None)
                if failed is not None:
                    raise failed.error
                alive = [j for j in jobs if j.is_alive()]
                if not alive:
                    break
                alive[0].join(0.1)
        except BaseException:
            self.close(False)
            raise
        self.responses(weights, sweep.result())


class _Job(threading.Thread):
    """A stage run in a daemon thread; ``result()`` its return value or its exception."""

    def __init__(self, fn, *args):
        super().__init__(daemon=True, name=f"bipedcli-{fn.__name__}")
        self.fn, self.args, self.value, self.error = fn, args, None, None
        self.start()

    def run(self) -> None:
        try:
            self.value = self.fn(*self.args)
        except BaseException as exc:  # noqa: BLE001  (raised by result() in the main thread)
            self.error = exc

    def result(self):
        self.join()
        if self.error is not None:
            raise self.error
        return self.value


def reproduce(cfg: Config, out: Path, workers: int, echo=print, stages: list[str] | None = None,
              analyze: AnalyzeConfig | None = None, figure_format: str = "png", pool=None) -> dict:
    """learn -> walk with K = 0.2, 0.5, 0.8 -> push sweep -> stability analyses -> report (``stages``: a subset
    of ``STAGES``, default all), skipping stages that are up to date; returns what each stage did, the
    report's data and the score D against the paper. ``pool``: one made by ``infra.pool.started_pool`` (the CLI
    starts it before importing this module); it is shut down at the end like the chain's own."""
    t_all = time.perf_counter()
    chain = _Chain(cfg, Path(out), workers, list(stages or STAGES), echo, analyze or AnalyzeConfig(), pool)
    ok = False
    with contextlib.ExitStack() as held:
        try:
            chain.out = out = check_out(out)  # inside: a refused OUT shuts the given pool down too
            refuse_links(out, stage_folders(cfg))
            # the whole run under OUT's lock: a second reproduce with another config is refused naming this one,
            # one with the same config waits and then finds the stages up to date
            held.enter_context(terminate_on_signals())
            held.enter_context(folder_lock(out, run_fingerprint(cfg, chain.acfg)))
            if uses_pool(chain.stages):
                _ = chain.pool  # started now: the workers import while this process learns
            weights, inputs = chain.learn()
            chain.middle(weights, inputs)
            ok = True
        finally:
            chain.close(ok)
        data = None
        if "report" in chain.stages:
            t0 = time.perf_counter()
            data = report_stage(out, out / "report", figure_format=figure_format)
            chain._say("report", f"built in {time.perf_counter() - t0:.1f} s", out / "report" / "report.html")
        score = results_score(out, cfg)  # the score D and its terms
    for line in describe(score) if score else []:
        echo(line)
    return {"stages": chain.done, "wall_time_s": time.perf_counter() - t_all, "report": data, "score": score}


def stage_folders(cfg: Config) -> list[str]:
    """The folders a reproduce run writes inside OUT."""
    return ["learn", *(f for _, f, _ in walk_runs(cfg)), "sweep", "floquet", "prc", "gsn", "report"]


def run_fingerprint(cfg: Config, acfg: AnalyzeConfig) -> str:
    """What OUT's lock records for a whole reproduce run: the config (with the robot's model files) and the
    analyses' settings."""
    blob = json.dumps(["reproduce", dump_with_model(cfg), acfg.model_dump(mode="json")], sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]
