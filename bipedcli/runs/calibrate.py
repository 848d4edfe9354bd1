"""`biped calibrate`: fit the assumptions the paper leaves open to some of its numbers, check on the rest.

A calibration file (YAML, strict)::

    name: calibrate
    config: null                          # base config file (relative to this file); default: the bundled one
    base: {sweep.warmup_s: 40}            # fixed overrides for every evaluation and the final config
    parameters:                           # config key -> [low, high]
      robot.boom.mass_x_kg: [1.0, 2.0]
    targets: [step_period_s, omega_rad_s, fwd_reset_max_n, fwd_reset_min_n]   # of score.KEYS; the rest held out
    fit_overrides: {sweep.phase_step_rad: 0.5}   # a coarser sweep while fitting
    optimizer: {popsize: 5, maxiter: 10, seed: 1}
    check: {seeds: 10, duration_s: 60}    # the calibrated config must walk this long from seeds 1..N
    # check.robustness (default true): then the robustness set's quick settings (robustness_set: a set file)

Each evaluation is a walk (``sim.duration_s``) and a push sweep of only the series the
targets need, on the fitting grid, in one worker task; its result is cached in
``OUT/evals/<fingerprint>.json`` as soon as it arrives, so a rerun replays the optimiser
from the cache and continues (the optimiser is seeded: the same file gives the same
path). A walk that falls, a warm-up that falls or a number that cannot be measured
costs ``fall_penalty`` plus the fraction of the walk not walked; a config that falls
from one of the perturbed starts ``robust.seeds`` (walked ``robust.duration_s`` each
before the sweep) costs ``robust.penalty`` plus its D over period and omega, unswept.

The optimiser is scipy's ``differential_evolution`` with ``workers`` = a map over the
command's one executor (a process pool or a Dask client's). Afterwards the defaults
and the calibrated config are run as a two-point study (``study.StudyRunner``) on the
full grid of the base config, on the same executor: D over the targets (fitted) and over
the held-out numbers, before and after. Outputs: ``calibrated.yaml`` (a full config,
for ``biped reproduce --config``), ``calibration.parquet`` (every evaluation),
``convergence.png``, ``calibration.json``; and (``check.robustness``) the calibrated config walked over the
robustness set's quick settings (``runs.robustness``) in ``OUT/robustness``.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from pydantic import Field, model_validator
from scipy.optimize import differential_evolution

from bipedcli.core.weights import WeightFile
from bipedcli.experiments import score as sc
from bipedcli.experiments.score import KEYS, SHORT
from bipedcli.experiments.sweep import SweepJob
from bipedcli.experiments.walk import walk_result
from bipedcli.graphics.plots import outside_legend
from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import read_text
from bipedcli.infra.jobs import Inline, Session, run_jobs, run_map
from bipedcli.infra.outputs import (
    check_out,
    folder_lock,
    prepare_dir,
    refuse_links,
    sha256_file,
    table_parquet,
    terminate_on_signals,
    to_json,
    write_atomic,
    write_set,
)
from bipedcli.robot.model import dump_with_model
from bipedcli.runs.calibration_summary import CalibrationCheck, CalibrationSummary, RobustnessCheck, SeedWalks
from bipedcli.runs.records import is_current
from bipedcli.runs.stages import (
    LEARN_FILES,
    _stage_fp,
    demo_path,
    learn_stage,
    weights_and_inputs,
    weights_key,
)
from bipedcli.experiments.conditions import load_set
from bipedcli.runs.robustness import run_robustness
from bipedcli.runs.study import StudyRunner
from bipedcli.runs.study_design import (
    Point,
    StudyFile,
    load_named_file,
    point_config,
    study_fingerprint,
)
from bipedcli.settings.config import LEARN_SECTIONS, Config, config_to_yaml, load_config
from bipedcli.settings.base import Bool, Float, Int, _Strict
from bipedcli.settings.limits import CalibrationName, check_calibration_size
from bipedcli.sim.loop import WalkSimulation

CALIB_FILES = ["calibrated.yaml", "calibration.parquet", "convergence.png", "calibration.json"]


class OptimizerConfig(_Strict):
    popsize: Int = Field(5, ge=1, le=100, description="population = popsize x number of parameters")
    maxiter: Int = Field(10, ge=0, le=1000, description="generations after the initial population")
    seed: Int = Field(1, ge=0)
    tol: Float = Field(0.01, ge=0)
    mutation: tuple[Float, Float] = (0.5, 1.0)
    recombination: Float = Field(0.7, ge=0, le=1)


class CheckConfig(_Strict):
    seeds: Int = Field(10, ge=0, le=1000, description="walk the calibrated config from seeds 1..N")
    duration_s: Float = Field(60.0, gt=0, le=3600)
    robustness: Bool = Field(True, description="walk the calibrated config over the robustness set (its quick "
                             "settings, biped robustness --quick) into OUT/robustness")
    robustness_set: str | None = Field(None, description="the robustness set file (default: the bundled one)")


class RobustConfig(_Strict):
    """Falls from perturbed starts: each evaluation first walks ``duration_s`` from seeds 1..N (stopping at the
    first fall); a config that falls costs ``penalty`` plus its D over period and omega, and is not swept."""

    seeds: Int = Field(10, ge=0, le=1000, description="0 = no start check")
    duration_s: Float = Field(7.0, gt=0, le=600, description="the starts' falls come in the first few seconds")
    penalty: Float = Field(1.0, gt=0)


class CalibrationFile(_Strict):
    name: CalibrationName | None = None
    description: str = ""
    config: str | None = None
    base: dict[str, Any] = {}
    parameters: dict[str, tuple[Float, Float]]
    targets: list[str]
    fit_overrides: dict[str, Any] = {}
    fall_penalty: Float = Field(3.0, gt=0)
    optimizer: OptimizerConfig = OptimizerConfig()
    robust: RobustConfig = RobustConfig()
    check: CheckConfig = CheckConfig()

    @model_validator(mode="after")
    def _check(self) -> "CalibrationFile":
        if not self.parameters:
            raise ValueError("parameters: at least one config key with [low, high]")
        for k, (lo, hi) in self.parameters.items():
            if not lo < hi:
                raise ValueError(f"parameters.{k}: low must be below high")
            if k.split(".")[0] in LEARN_SECTIONS or k == "seed":
                raise ValueError(f"parameters.{k}: learning keys and the seed are not calibrated")
        bad = [t for t in self.targets if t not in KEYS]
        if bad or not self.targets or len(set(self.targets)) != len(self.targets):
            raise ValueError(f"targets: a subset of {', '.join(KEYS)}, each once (got {bad or self.targets})")
        check_calibration_size(self.optimizer.popsize, len(self.parameters), self.optimizer.maxiter)
        return self


def load_calibration(path: Path) -> CalibrationFile:
    return load_named_file(path, CalibrationFile, "calibration file", "")


def _round(v: float) -> float:
    return float(f"{v:.6g}")


def config_at(calib: CalibrationFile, x, fitting: bool, where: str = "calibration") -> Config:
    values = dict(calib.base)
    if fitting:
        values.update(calib.fit_overrides)
    if x is not None:
        values.update({k: _round(v) for k, v in zip(calib.parameters, x)})
    try:
        return load_config(calib.config, [], values)
    except BipedError as exc:
        raise BipedError(f"{where}: {exc}") from None


def check_bounds(calib: CalibrationFile) -> None:
    """Every parameter at its low and at its high bound (the others at their midpoints) is a valid config, with
    and without the fit's overrides: checked before anything is learned or simulated, one line otherwise."""
    mid = [(lo + hi) / 2 for lo, hi in calib.parameters.values()]
    for i, (key, (lo, hi)) in enumerate(calib.parameters.items()):
        for v, which in ((lo, "low"), (hi, "high")):
            x = list(mid)
            x[i] = v
            for fitting in (True, False):
                config_at(calib, x, fitting, where=f"calibration parameters.{key}: its {which} bound {v:g}")


def needed_series(targets: list[str]) -> tuple[list[str], list[str]]:
    """The sweep directions and conditions the targets need (none: no sweep)."""
    d, c = set(), set()
    for t in targets:
        if t.startswith("fwd_reset"):
            d.add("forward"), c.add("phase_reset")
        elif t.startswith("bwd_reset"):
            d.add("backward"), c.add("phase_reset")
        elif t.startswith("fwd_no_reset"):
            d.add("forward"), c.add("no_phase_reset")
    order_d = [x for x in ("forward", "backward") if x in d]
    order_c = [x for x in ("phase_reset", "no_phase_reset") if x in c]
    return order_d, order_c


# --------------------------------------------------------------------------- one evaluation (a worker task)
def evaluate_task(cfg_json: str, weights_json: str, targets: list[str], fall_penalty: float,
                  robust: dict | None = None) -> dict:
    """Walk, the starts from perturbed seeds, then the targets' push series on the fitting grid; the numbers,
    the terms and the objective."""

    t0 = time.perf_counter()
    cfg = Config.model_validate_json(cfg_json)
    weights = WeightFile.model_validate_json(weights_json)
    sim = WalkSimulation(cfg, weights)
    sim.run(cfg.sim.duration_s, log_every=max(cfg.sim.log_every, 50))
    walk = walk_result(cfg, sim, time.perf_counter() - t0).summary
    out: dict[str, Any] = {"fell": bool(walk["fell"]), "fall_time_s": walk["fall_time_s"],
                           "step_period_s": walk["step_period_s"], "omega_final_rad_s": walk["omega_final_rad_s"],
                           "n_steps": walk["n_steps"], "sweep_failure": "", "trials": 0}
    df = None
    out["start_falls_seed"] = None
    if robust and robust.get("seeds") and not walk["fell"]:
        for seed in range(1, int(robust["seeds"]) + 1):
            s_sim = WalkSimulation(cfg.model_copy(update={"seed": seed}), weights)
            s_sim.run(float(robust["duration_s"]))
            if s_sim.fell:
                out["start_falls_seed"] = seed
                break
    directions, conditions = needed_series(targets)
    if out["start_falls_seed"] is not None:
        directions = []  # not swept: it does not start reliably
    if directions and not walk["fell"]:
        sw = cfg.sweep.model_copy(update={"directions": directions, "conditions": conditions})
        cfg2 = cfg.model_copy(update={"sweep": sw})
        job = SweepJob(cfg2, weights_json, on_fail=lambda j, exc: out.update(sweep_failure=str(exc)))
        res = run_jobs([job], Session(Inline()))[0]  # in this worker: the sweep's job (sweep.bracket honoured)
        if res is not None:
            out["trials"] = res[0]["trials_total"]
            df = res[1]
            out["unpushed_survives"] = job.meta["unpushed_survives"]
    nums = sc.numbers(None if walk["fell"] else walk, df)
    s = sc.score(nums, keys=targets, floor_n=cfg.sweep.resolution_n)
    out["numbers"] = nums
    out["terms"] = s["terms"]
    out["D_fit"] = s["D"]
    bad = walk["fell"] or out["sweep_failure"] or (not s["complete"] and out["start_falls_seed"] is None)
    if out["start_falls_seed"] is not None and not walk["fell"]:
        gait = sc.score(nums, keys=[k for k in targets if k in ("step_period_s", "omega_rad_s")] or ["omega_rad_s"])
        out["objective"] = float(robust["penalty"]) + (gait["D"] if gait["D"] is not None else 1.0)
    elif bad:
        dur = cfg.sim.duration_s
        walked = min(walk["fall_time_s"] if walk["fall_time_s"] is not None else dur, dur) / dur
        out["objective"] = fall_penalty + (1.0 - walked) + (0.0 if s["D"] is None else min(s["D"], 1.0))
    else:
        out["objective"] = s["D"]
    out["wall_s"] = time.perf_counter() - t0
    return out


def walk_check_task(cfg_json: str, weights_json: str, duration: float) -> dict:
    cfg = Config.model_validate_json(cfg_json)
    sim = WalkSimulation(cfg, WeightFile.model_validate_json(weights_json))
    sim.run(duration)
    return {"seed": cfg.seed, "fell": bool(sim.fell), "fall_time_s": sim.fall_time, "omega_rad_s": sim.ctrl.omega_ref}


# --------------------------------------------------------------------------- the run
class _Evaluator:
    """The optimiser's map: cached evaluations, the rest submitted to the one executor at once."""

    def __init__(self, calib: CalibrationFile, out: Path, session: Session, weights_json: str, wkey: str, echo):
        self.calib, self.out, self.session, self.wj, self.wkey, self.echo = calib, out, session, weights_json, wkey, echo
        self.evals: list[dict] = []
        self.generation = 0
        self.computed = 0
        self.reused = 0
        (out / "evals").mkdir(parents=True, exist_ok=True)

    def fingerprint(self, cfg: Config) -> str:
        return hashlib.sha256(json.dumps([dump_with_model(cfg), self.wkey, self.calib.targets,
                                          self.calib.fall_penalty, self.calib.robust.model_dump()],
                                         sort_keys=True).encode()).hexdigest()[:16]

    def __call__(self, func, population) -> list[float]:
        xs = [list(map(float, x)) for x in population]
        cfgs = [config_at(self.calib, x, True) for x in xs]
        fps = [self.fingerprint(c) for c in cfgs]
        results: dict[str, dict] = {}
        todo: dict[str, Config] = {}
        for fp, c in zip(fps, cfgs):
            if fp in results or fp in todo:
                continue
            path = self.out / "evals" / f"{fp}.json"
            try:
                results[fp] = json.loads(read_text(path))
                self.reused += 1
                continue
            except (OSError, ValueError):
                todo[fp] = c
        names = list(todo)

        def arrived(k: int, r: dict) -> None:
            results[names[k]] = r
            write_atomic(self.out / "evals" / f"{names[k]}.json", to_json(r))  # cached at once
            self.computed += 1

        run_map(evaluate_task, [(c.model_dump_json(), self.wj, self.calib.targets, self.calib.fall_penalty,
                                 self.calib.robust.model_dump()) for c in todo.values()], self.session, each=arrived)
        vals = []
        for x, fp in zip(xs, fps):
            r = results[fp]
            self.evals.append({"evaluation": len(self.evals), "generation": self.generation, "fingerprint": fp,
                               **{k: _round(v) for k, v in zip(self.calib.parameters, x)}, **_flat(r)})
            vals.append(float(r["objective"]))
        best = min(e["objective"] for e in self.evals)
        self.echo(f"gen {self.generation:>3}  {len(xs)} evaluations, best objective so far {best:.4f}")
        self.generation += 1
        return vals


def _flat(r: dict) -> dict:
    row = {"objective": r["objective"], "D_fit": r.get("D_fit"), "fell": r["fell"], "fall_time_s": r["fall_time_s"],
           "sweep_failure": r.get("sweep_failure", ""), "trials": r.get("trials", 0),
           "start_falls_seed": r.get("start_falls_seed")}
    for k, v in (r.get("numbers") or {}).items():
        row[k] = v
    for k, v in (r.get("terms") or {}).items():
        row[f"term_{k}"] = v
    return row


def _placeholder_objective(x):  # pragma: no cover  (never called: the map computes every evaluation)
    raise RuntimeError("evaluated through the calibration's map")


#: what a calibration folder holds: its files, the learned weights, the evaluation cache, the check's study
CALIB_KNOWN = CALIB_FILES + ["learn", "evals", "check", "robustness"]


def run_calibration(calib: CalibrationFile, out: Path, executor=None, workers: int = 1, echo=print) -> dict:
    out = check_out(out, expect=CALIB_FILES, allowed=CALIB_KNOWN)
    refuse_links(out, ["learn", "evals", "check", "robustness"])  # folders inside OUT are never written through
    check_bounds(calib)
    if calib.check.robustness:
        load_set(calib.check.robustness_set)  # a bad set file: one line now, not after the fit
    fp = hashlib.sha256(json.dumps(calib.model_dump(mode="json"), sort_keys=True).encode()).hexdigest()[:16]
    with terminate_on_signals(), folder_lock(out, fp):
        prepare_dir(out)
        return _run(calib, out, executor, workers, echo)


def _run(calib: CalibrationFile, out: Path, executor, workers: int, echo) -> dict:
    t0 = time.perf_counter()
    base_cfg = config_at(calib, None, False)
    lfp = _stage_fp("learn", base_cfg, {"demo": sha256_file(demo_path(base_cfg))})
    ldir = out / "learn"
    with folder_lock(ldir, lfp):
        if not is_current(ldir, lfp, LEARN_FILES):
            learn_stage(base_cfg, ldir, stage_fp=lfp)
    weights, _ = weights_and_inputs(ldir / "weights.json", base_cfg.model_copy(deep=True))
    wj, wkey = weights.model_dump_json(), weights_key(weights)
    with Session(executor, workers) as session:
        ev = _Evaluator(calib, out, session, wj, wkey, echo)
        bounds = list(calib.parameters.values())
        o = calib.optimizer
        t_fit = time.perf_counter()
        res = differential_evolution(_placeholder_objective, bounds, popsize=o.popsize, maxiter=o.maxiter,
                                     tol=o.tol, mutation=o.mutation, recombination=o.recombination, rng=o.seed,
                                     polish=False, init="latinhypercube", updating="deferred", workers=ev)
        fit_wall = time.perf_counter() - t_fit
        evals = pd.DataFrame(ev.evals)
        best_i = int(evals["objective"].astype(float).idxmin())
        best_x = [float(evals.loc[best_i, k]) for k in calib.parameters]
        best = dict(zip(calib.parameters, best_x))
        echo(f"fit      {len(evals)} evaluations ({ev.computed} computed now, {ev.reused} from the cache) in "
             f"{fit_wall:.1f} s; best objective {evals.loc[best_i, 'objective']:.4f} at "
             + ", ".join(f"{k}={v:g}" for k, v in best.items()))
        # ------------------------------------------------------------- the check: defaults vs calibrated, full grid
        check = _final_check(calib, out, session, workers, best_x, wj, echo)
        if calib.check.robustness:
            check.robustness = _robustness_check(calib, best_x, out, session.executor, workers, echo)
    final_cfg = config_at(calib, best_x, False)
    header = (f"# biped calibrate {calib.name}: {', '.join(f'{k} = {v:g}' for k, v in best.items())}\n"
              f"# fitted to {', '.join(calib.targets)}; D before/after in calibration.json\n")
    held = [k for k in KEYS if k not in calib.targets]
    summary = CalibrationSummary(
        name=calib.name, description=calib.description,
        parameters={k: list(v) for k, v in calib.parameters.items()}, targets=calib.targets, held_out=held,
        best=best, evaluations=len(evals), evaluations_computed_now=ev.computed, evaluations_cached=ev.reused,
        optimizer={"nit": int(res.nit), "nfev": int(len(evals)), "message": str(res.message),
                   "best_objective": float(evals.loc[best_i, "objective"])},
        fit_wall_time_s=fit_wall, wall_time_s=time.perf_counter() - t0, check=check).to_dict()
    summary["lines"] = summary_lines(summary)
    # the four files as one set (staged, swapped in): a kill leaves the previous calibration's, never a mix
    write_set(out, {"calibrated.yaml": header + config_to_yaml(final_cfg),
                    "calibration.parquet": table_parquet(_typed(evals)),
                    "convergence.png": convergence_figure(evals, calib),
                    "calibration.json": to_json({k: v for k, v in summary.items() if k != "lines"})},
              keep=("learn", "evals", "check", "robustness"), known=CALIB_KNOWN)
    return summary


def _typed(df):
    df = df.copy()
    for c in df.columns:
        if df[c].dtype == object and c not in ("sweep_failure", "fingerprint"):
            df[c] = pd.to_numeric(df[c], errors="coerce")
    return df


def _final_check(calib: CalibrationFile, out: Path, session: Session, workers: int, best_x, wj: str,
                 echo) -> CalibrationCheck:
    """Defaults and calibrated config on the base's full grid (a two-point study on the same executor), and the
    calibrated config's walks from seeds 1..N."""


    base_values = dict(calib.base)
    cal_values = {k: _round(v) for k, v in zip(calib.parameters, best_x)}
    rows = [("defaults", {}), ("calibrated", cal_values)]
    st = StudyFile(name=f"{calib.name}-check", config=calib.config, base=base_values, stages=["walk", "sweep"])
    pts = []
    for i, (label, vals) in enumerate(rows):
        p = Point(i, vals, 0, label)
        p.cfg = point_config(st, vals, None, label)
        p.seed = p.cfg.seed
        pts.append(p)
    fp = study_fingerprint(st, pts)
    t0 = time.perf_counter()
    runner = StudyRunner(st, out / "check" / fp, executor=session.executor, workers=workers, points=pts)
    runner.run()
    df = runner.table()
    check_wall = time.perf_counter() - t0
    held = [k for k in KEYS if k not in calib.targets]
    scores = {}
    for label, r in zip(("defaults", "calibrated"), df.to_dict("records")):
        nums = {"step_period_s": r["step_period_s"], "omega_rad_s": r["omega_final_rad_s"],
                "fwd_reset_max_n": r["fwd_reset_max_n"], "fwd_reset_min_n": r["fwd_reset_min_n"],
                "bwd_reset_max_n": r["bwd_reset_max_n"], "bwd_reset_min_n": r["bwd_reset_min_n"],
                "fwd_no_reset_at_1.1_n": r["fwd_no_reset_at_1.1_n"]}
        nums = {k: (None if v is None or (isinstance(v, float) and math.isnan(v)) else float(v)) for k, v in nums.items()}
        floor = pts[0].cfg.sweep.resolution_n
        scores[label] = {"numbers": nums, "fitted": sc.score(nums, calib.targets, floor),
                         "held_out": sc.score(nums, held, floor) if held else None,
                         "all": sc.score(nums, floor_n=floor), "fell": bool(r["fell"])}
    # the calibrated config walks check.duration_s from seeds 1..N
    final_cfg = config_at(calib, best_x, False)
    t1 = time.perf_counter()
    walks = run_map(walk_check_task, [(final_cfg.model_copy(update={"seed": s}).model_dump_json(), wj,
                                       calib.check.duration_s) for s in range(1, calib.check.seeds + 1)], session)
    n_ok = sum(not w["fell"] for w in walks)
    echo(f"check    full grid for defaults and calibrated in {check_wall:.1f} s; calibrated walks "
         f"{calib.check.duration_s:g} s from {n_ok} of {len(walks)} seeds ({time.perf_counter() - t1:.1f} s)")
    return CalibrationCheck(str(runner.out), check_wall, scores,
                            SeedWalks(calib.check.duration_s, n_ok, len(walks), walks))


def _robustness_check(calib: CalibrationFile, best_x, out: Path, ex, workers: int, echo) -> RobustnessCheck:
    """The calibrated config (the calibration's base and the fitted values) over the robustness set's quick
    settings, on the same executor; its table in OUT/robustness."""
    values = {**calib.base, **{k: _round(v) for k, v in zip(calib.parameters, best_x)}}
    sets = [f"{k}={json.dumps(v)}" for k, v in values.items()]
    r = run_robustness(out / "robustness", config=calib.config, sets=sets,
                       set_file=calib.check.robustness_set, quick=True, executor=ex, workers=workers)
    echo(f"check    calibrated config on the robustness set ({r['set']}, seeds 1..{len(r['seeds'])}, "
         f"{r['duration_s']:g} s): {100 * r['fraction_passed']:.0f} % passed, worst {r['worst_condition'] or 'none'}")
    return RobustnessCheck("robustness", r["set"], r["fraction_passed"], r["fraction_walked"], r["worst_condition"],
                           r["walks"])


def summary_lines(s: dict) -> list[str]:
    sc_ = s["check"]["scores"]
    d, c = sc_["defaults"], sc_["calibrated"]

    def f(x):
        return "n/a" if x is None else f"{x:.3f}"

    lines = [f"{'number':<20} {'role':<9} {'paper':>7} {'defaults':>9} {'calibrated':>11}"]
    for k in KEYS:
        role = "fitted" if k in s["targets"] else "held out"
        lines.append(f"{SHORT[k]:<20} {role:<9} {d['all']['paper'][k]:>7g} {f(abs(d['numbers'][k]) if d['numbers'][k] is not None else None):>9} "
                     f"{f(abs(c['numbers'][k]) if c['numbers'][k] is not None else None):>11}")
    lines.append(f"D fitted      defaults {f(d['fitted']['D'])}  calibrated {f(c['fitted']['D'])}")
    if d["held_out"] is not None:
        lines.append(f"D held out    defaults {f(d['held_out']['D'])}  calibrated {f(c['held_out']['D'])}")
    lines.append(f"D all seven   defaults {f(d['all']['D'])}  calibrated {f(c['all']['D'])}")
    w = s["check"]["seed_walks"]
    lines.append(f"walks        calibrated config walked {w['duration_s']:g} s from {w['walked']} of {w['of']} seeds")
    r = s["check"].get("robustness")
    if r:
        lines.append(f"robustness   {100 * r['fraction_passed']:.0f} % of {r['walks']} walks of the set passed, worst "
                     f"{r['worst_condition'] or 'none'} (OUT/robustness)")
    lines.append(f"time         fit {s['fit_wall_time_s']:.1f} s, check {s['check']['wall_time_s']:.1f} s, "
                 f"total {s['wall_time_s']:.1f} s")
    return lines


def convergence_figure(evals, calib: CalibrationFile) -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    obj = evals["objective"].to_numpy(float)
    n = len(calib.parameters)
    fig, axs = plt.subplots(1, 1 + n, figsize=(4.2 + 2.6 * n, 3.4), squeeze=False)
    a = axs[0, 0]
    a.semilogy(np.arange(obj.size), obj, ".", ms=3, color="0.6", label="evaluation")
    a.semilogy(np.arange(obj.size), np.minimum.accumulate(obj), "-", color="tab:red", label="best so far")
    a.set_xlabel("evaluation")
    a.set_ylabel("objective (D over the targets; falls penalised)")
    outside_legend(a)
    a.set_title(f"{calib.name}: convergence", fontsize=9)
    for ax, k in zip(axs[0, 1:], calib.parameters):
        ax.scatter(evals[k], obj, c=evals["generation"], s=8, cmap="viridis")
        ax.set_yscale("log")
        ax.set_xlabel(k, fontsize=7)
        ax.tick_params(labelsize=7)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()
