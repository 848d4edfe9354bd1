"""``biped variants``: which robot the paper had (issue 17). Each boom variant walks from seeds 1..N and takes
the push sweep, so the report can put them side by side: walks or not, period, omega, the score D and the push
curves over the paper's points.

The variants (``settings.variants.VARIANTS``): the defaults (a boom that keeps the sagittal plane and leaves the torso's pitch
free, eq 17 without offset: the paper's set-up as far as it says), ``configs/spring_boom.yaml`` (a pitch
spring to the world and the reset offset alpha = 0.25 rad: two parts the paper does not have) and the
defaults with a boom that locks the torso's pitch (a part the paper does not have). OUT/<variant>/ holds
variant.json and config.yaml, with the sweep stage's folder in sweep/ (the sweep's own files and store).
"""

from __future__ import annotations

import hashlib
import json
import statistics
import time
from pathlib import Path

import pandas as pd

from bipedcli.experiments import score as sc
from bipedcli.experiments.conditions import load_set
from bipedcli.infra.errors import BipedError
from bipedcli.infra.outputs import check_out, folder_lock, refuse_links, terminate_on_signals, to_json, write_set
from bipedcli.infra.paths import CONFIGS
from bipedcli.infra.jobs import Session, run_map
from bipedcli.robot.model import dump_with_model
from bipedcli.runs.robustness import run_robustness
from bipedcli.runs.stages import SWEEP_FILES, SWEEP_KNOWN, sweep_stage, walk_task, weights_and_inputs
from bipedcli.settings.config import LEARN_SECTIONS, Config, config_to_yaml, load_config
from bipedcli.settings.variants import NAMES, VARIANTS

#: --quick: the sweep of ``biped reproduce --quick`` (a 0.5 rad grid searched to 0.25 N) and 20 s walks
QUICK = ["sim.duration_s=20", "sweep.phase_step_rad=0.5", "sweep.resolution_n=0.25"]
FULL = ["sim.duration_s=60"]  # issue 17's test: 60 s from every seed (the sweep: the config's own grid)
FILES = ["variant.json", "config.yaml"]
ROBUSTNESS = "robustness"  # OUT/<variant>/robustness: the robustness set's quick settings (biped robustness --quick)


def _walk_calls(cfg: Config, weights_json: str, seeds: list[int]) -> list[tuple]:
    """The walks of a variant from ``seeds`` as ``walk_task`` calls (summaries only)."""
    calls = []
    for seed in seeds:
        c = cfg.model_copy(deep=True)
        c.seed = seed
        calls.append((c.model_dump_json(), weights_json, "summary"))
    return calls


def _gait(summaries: list[dict]) -> dict:
    """Walks or not from how many seeds, and the walkers' mean period and omega (None without a walker)."""
    walkers = [s for s in summaries if not s.get("fell")]
    mean = (lambda key: statistics.fmean(float(s[key]) for s in walkers) if walkers else None)
    return {"seeds": [s.get("seed") for s in summaries], "walked": len(walkers), "of": len(summaries),
            "falls_at_s": [s.get("fall_time_s") for s in summaries if s.get("fell")],
            "step_period_s": mean("step_period_s"), "omega_final_rad_s": mean("omega_final_rad_s")}


def _robustness(pool, workers: int, config: str, sets, folder: Path, set_file) -> dict:
    """The variant on the robustness set with its quick settings (``biped robustness --quick``), on the pool."""
    s = run_robustness(folder, config=CONFIGS / config, sets=list(sets), quick=True, executor=pool, workers=workers,
                       set_file=set_file)
    return {"folder": ROBUSTNESS, "fraction_passed": s["fraction_passed"], "fraction_walked": s["fraction_walked"],
            "worst_condition": s["worst_condition"], "walks": s["walks"], "seeds": s["seeds"],
            "duration_s": s["duration_s"]}


def check_targets(out: Path, names: list[str]) -> None:
    """Every folder a run writes (OUT/<variant>, its sweep/), checked before anything is computed: no symbolic
    link leading out of OUT, nothing in them that is not an output of this command."""
    refuse_links(out, [p for n in names for p in (n, f"{n}/sweep", f"{n}/{ROBUSTNESS}")])
    for name in names:
        check_out(out / name, expect=FILES, allowed=FILES + ["sweep", ROBUSTNESS])
        check_out(out / name / "sweep", expect=SWEEP_FILES, allowed=SWEEP_KNOWN)


def run_variants(out: Path, seeds: list[int], quick: bool = False, workers: int = 1, echo=print,
                 only: list[str] | None = None, robustness: bool = True, robustness_set=None) -> dict[str, dict]:
    """Every variant (or those named in ``only``): its walks from ``seeds`` (summaries only), then its push sweep
    (not computed for a gait that falls in the sweep's warm-up: the reason is recorded) and (``robustness``) the
    robustness set's quick settings (``robustness_set``: a set file, default the bundled one); returns
    variant.json's content by variant."""
    if robustness:
        load_set(robustness_set)  # a bad set file: one line before anything runs
    for name in only or []:
        if name not in NAMES:
            raise BipedError(f"unknown variant {name!r}; the variants are {', '.join(NAMES)}")
    chosen = [v for v in VARIANTS if not only or v[0] in only]
    out = check_out(out)
    plans = []
    for name, config, sets, parts in chosen:
        cfg = load_config(CONFIGS / config, list(sets) + (QUICK if quick else FULL))  # the bundled file
        plans.append((name, config, sets, parts, cfg))
    check_targets(out, [p[0] for p in plans])
    fp = hashlib.sha256(json.dumps([[dump_with_model(p[4]) for p in plans], seeds, robustness,
                                 str(robustness_set)]).encode()).hexdigest()[:16]
    with terminate_on_signals(), folder_lock(out, fp):  # the whole run: another one on OUT is refused or waits
        check_targets(out, [p[0] for p in plans])  # again: a run we waited for may have changed OUT
        return _run(out, plans, seeds, quick, workers, echo, robustness, robustness_set)


def _run(out: Path, plans: list, seeds: list[int], quick: bool, workers: int, echo, robustness: bool,
         robustness_set) -> dict[str, dict]:
    results: dict[str, dict] = {}
    with Session(workers=workers) as session:  # the run's pool, released in one place
        pool, learned, learned_by, calls = session.executor, {}, {}, []
        for name, _, _, _, cfg in plans:  # variants whose learning sections agree share one learning
            key = cfg.model_dump_json(include=set(LEARN_SECTIONS))
            if key not in learned:
                learned[key] = weights_and_inputs(None, cfg)
            learned_by[name] = weights, _ = learned[key]
            calls += _walk_calls(cfg, weights.model_dump_json(), seeds)
        summaries = iter(run_map(walk_task, calls, session))  # every variant's walks at once: the pool stays busy
        walks = {p[0]: [next(summaries)[1] | {"seed": s} for s in seeds] for p in plans}
        for name, config, sets, parts, cfg in plans:
            t0 = time.perf_counter()
            weights, inputs = learned_by[name]
            gait = _gait(walks[name])
            echo(f"{name:<8} walks from {gait['walked']} of {gait['of']} seeds")
            sweep_dir, sweep = out / name / "sweep", None
            try:
                sweep = sweep_stage(cfg, weights, inputs, sweep_dir, executor=pool, label=f"{workers} worker(s)")
                swept = None
            except BipedError as exc:  # a gait that falls in the warm-up: said, not the end of the run
                swept = str(exc)
            rob = _robustness(pool, workers, config, sets, out / name / ROBUSTNESS, robustness_set) \
                if robustness else None
            if rob is not None:
                echo(f"{name:<8} robustness set (quick): {100 * rob['fraction_passed']:.0f} % passed, worst "
                     f"{rob['worst_condition'] or 'none'}")
            df = pd.read_parquet(sweep_dir / "sweep.parquet") if sweep is not None else None
            s = sc.score(sc.numbers({"step_period_s": gait["step_period_s"],
                                     "omega_final_rad_s": gait["omega_final_rad_s"],
                                     "fell": gait["walked"] == 0}, df))
            results[name] = {"variant": name, "config": config, "overrides": list(sets), "parts_not_in_paper": parts,
                             "quick": quick, **gait, "sweep": "sweep" if sweep is not None else None,
                             "sweep_not_computed": swept, "score": s, "robustness": rob,
                             "wall_time_s": time.perf_counter() - t0}
            keep = (("sweep",) if (sweep_dir / SWEEP_FILES[0]).is_file() else ()) + ((ROBUSTNESS,) if rob else ())
            write_set(out / name, {"variant.json": to_json(results[name]), "config.yaml": config_to_yaml(cfg)},
                      keep=keep, known=FILES + ["sweep", ROBUSTNESS])
            d = s["D"]
            echo(f"{name:<8} D = {'n/a' if d is None else f'{d:.3f}'} over {s['n_terms']} of 7 numbers"
                 + (f"; sweep not computed: {swept}" if swept else ""))
    return results
