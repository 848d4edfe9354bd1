"""The pipeline's stages as functions (config in, output folder written): used by the CLI and by reproduce.

Each stage checks its --out and takes the folder's lock before computing anything
(``outputs.stage_guard``), computes everything, and then writes its files as one set
(``outputs.write_set``: staged beside the folder and swapped in). Given a
``stage_fp``, a stage also leaves ``stage.json`` in the set: the fingerprint of its
config and inputs and the sha256 of every file, so that ``biped reproduce`` skips a
stage only when its files are exactly the ones that stage wrote.
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

from bipedcli.core.weights import WeightFile, load_weights
from bipedcli.experiments.score import describe, results_score
from bipedcli.experiments.stability.floquet import FLOQUET_FILES
from bipedcli.experiments.stability.options import AnalyzeConfig
from bipedcli.experiments.stability.prc import GSN_FILES, PRC_FILES, push_force
from bipedcli.experiments.sweep import fingerprint, run_sweep
from bipedcli.experiments.sweep import fingerprint as sweep_fingerprint
from bipedcli.experiments.walk import artefacts, run_walk
from bipedcli.graphics.plots import learn_figure, sweep_figure
from bipedcli.infra.outputs import (
    check_out,
    folder_lock,
    provenance,
    sha256_file,
    stage_guard,
    table_parquet,
    to_json,
    write_set,
)
from bipedcli.infra.paths import DEFAULT_DEMO
from bipedcli.inputs.demonstration import file_sha256, load_demonstration
from bipedcli.inputs.learn import learn
from bipedcli.report.data import REPORT_FILES, check_results, is_report_file
from bipedcli.report.report import build
from bipedcli.runs.analyses import (
    analysis_fingerprint,
    floquet_stage,
    gsn_stage,
    prc_stage,
)
from bipedcli.runs.records import STAGE_FILE, is_current, with_record
from bipedcli.settings.config import LEARN_SECTIONS, Config, config_to_yaml

# --------------------------------------------------------------------------- learn
LEARN_FILES = ["weights.json", "summary.json", "config.yaml", "learn.png"]


def demo_path(cfg: Config) -> Path:
    return Path(cfg.demo.path) if cfg.demo.path else DEFAULT_DEMO


def weights_and_inputs(path: Path | None, cfg: Config) -> tuple[WeightFile, dict]:
    """The weight file at ``path`` (or weights learned now from the config's demo) and the input hashes."""

    if path is not None:
        w = load_weights(path)
        adopt_learn_sections(cfg, w)
        return w, {"weights": str(path), "weights_sha256": file_sha256(path),
                   "demo_sha256": w.provenance.get("inputs", {}).get("demo")}

    demo = demo_path(cfg)
    w = learn(cfg, load_demonstration(demo, cfg.demo, cfg.period.min_period_s)).weights
    return w, {"weights": f"learned from {demo}", "demo_sha256": w.provenance["inputs"]["demo"]}


def adopt_learn_sections(cfg: Config, weights: WeightFile) -> None:
    """Make ``cfg``'s learning sections (demo, period, dmp, lwr) those the weight file was learned with,
    so that the config.yaml written beside a walk or sweep describes its weights (not the defaults)."""
    learned = weights.provenance.get("config")
    if not isinstance(learned, dict):
        return
    try:
        parsed = Config.model_validate({k: learned[k] for k in LEARN_SECTIONS if k in learned})
    except (ValueError, TypeError):
        return  # a weight file from another version: its config is not ours to trust
    for k in LEARN_SECTIONS:
        if k in learned:
            setattr(cfg, k, getattr(parsed, k))


def learn_stage(cfg: Config, out: Path, stage_fp: str | None = None) -> dict:
    path = demo_path(cfg)
    lock_fp = stage_fp or _stage_fp("learn", cfg, {"demo": sha256_file(path)})
    with stage_guard(out, lock_fp, expect=LEARN_FILES):
        t0 = time.perf_counter()
        result = learn(cfg, load_demonstration(path, cfg.demo, cfg.period.min_period_s))
        summary = dict(result.summary)
        summary["wall_time_s"] = time.perf_counter() - t0
        summary["provenance"] = {k: v for k, v in result.weights.provenance.items() if k != "config"}
        write_set(out, with_record({
            "weights.json": result.weights.model_dump_json(indent=1) + "\n",
            "summary.json": to_json(summary),
            "config.yaml": config_to_yaml(cfg),
            "learn.png": learn_figure(result),
        }, stage_fp), known=LEARN_FILES + [STAGE_FILE])
    return summary


# --------------------------------------------------------------------------- walk
WALK_FILES = ["summary.json", "config.yaml", "timeseries.parquet", "steps.parquet", "walk.rrd", "filmstrip.png"]
WALK_KNOWN = WALK_FILES + ["walk.png", STAGE_FILE]
#: a study's walk with ``walk_files: summary`` (a subset of WALK_FILES)
WALK_SUMMARY_FILES = ["summary.json", "config.yaml", "steps.parquet"]


def walk_fp(cfg: Config, inputs: dict) -> str:
    return _stage_fp("walk", cfg, {"weights": inputs.get("weights_sha256") or inputs.get("demo_sha256")})


def walk_stage(cfg: Config, weights: WeightFile, inputs: dict, out: Path, progress=None,
               stage_fp: str | None = None, run=None) -> dict:
    """``run``: what simulates (default ``walk.run_walk``; ``viewer.view_walk`` for ``biped walk --view``)."""

    with stage_guard(out, stage_fp or walk_fp(cfg, inputs), expect=WALK_FILES):
        result = (run or run_walk)(cfg, weights, progress=progress)
        files = dict(artefacts(result))
        s = result.summary
        s["provenance"] = provenance(inputs)
        files.update({"summary.json": to_json(s), "config.yaml": config_to_yaml(cfg)})
        write_set(out, with_record(files, stage_fp), known=WALK_KNOWN)
    return s


# --------------------------------------------------------------------------- sweep
SWEEP_FILES = ["summary.json", "config.yaml", "sweep.parquet", "sweep.png"]
SWEEP_STORE = ("series", "store.json")  # the resumable store: carried over when the final files are swapped in


def sweep_stage(cfg: Config, weights: WeightFile, inputs: dict, out: Path, executor=None, workers: int = 1,
                progress=None, label: str | None = None, stage_fp: str | None = None) -> dict:

    with stage_guard(out, stage_fp or fingerprint(cfg, weights), expect=SWEEP_FILES):
        summary, df = run_sweep(cfg, weights, out, executor=executor, workers=workers, progress=progress)
        summary["workers"] = label or workers
        summary["provenance"] = provenance(inputs)
        write_set(out, with_record({"summary.json": to_json(summary), "config.yaml": config_to_yaml(cfg),
                                     "sweep.parquet": table_parquet(df), "sweep.png": sweep_figure(df)}, stage_fp),
                  keep=SWEEP_STORE, known=SWEEP_FILES + [STAGE_FILE])
    return summary


# --------------------------------------------------------------------------- report
def report_stage(results: Path, out: Path, stage_fp: str | None = None) -> dict:
    check_results(results)
    fp = stage_fp or hashlib.sha256(str(Path(results).resolve()).encode()).hexdigest()[:16]
    with stage_guard(out, fp, expect=["report.html", "report.json"]):
        doc, figs, data = build(results)
        files = dict(figs)
        files["report.html"] = doc
        files["report.json"] = to_json(data)
        older = [p.name for p in Path(out).iterdir() if is_report_file(p.name)] if Path(out).is_dir() else []
        write_set(out, with_record(files, stage_fp), known=REPORT_FILES + older + [STAGE_FILE])
    return data


# --------------------------------------------------------------------------- reproduce
GAINS = (0.2, 0.5, 0.8)  # the paper's K of Fig. 5
FULL = ["sim.duration_s=150"]  # K = 0.2 needs about 250 steps to converge
QUICK = ["sim.duration_s=40", "sweep.phase_step_rad=0.5"]


def weights_key(weights: WeightFile) -> str:
    """The weights' numbers (their provenance, a time stamp among it, left out)."""
    w = weights.model_dump(mode="json")
    w.pop("provenance", None)
    return hashlib.sha256(json.dumps(w, sort_keys=True).encode()).hexdigest()[:16]


def _stage_fp(stage: str, cfg: Config, inputs: dict) -> str:
    """What a learn or walk stage depends on (the sweep's is ``sweep.fingerprint``)."""
    dump = cfg.model_dump(mode="json")
    if stage == "learn":
        dump = {k: dump[k] for k in LEARN_SECTIONS}
    else:
        dump.pop("sweep", None)
    blob = json.dumps([stage, dump, inputs], sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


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


def analyses(cfg: Config, weights: WeightFile, out: Path, sweep_dir: Path, workers: int, run) -> None:
    """The stability analyses of reproduce (``biped analyze``): Floquet multipliers, then the PRC on the sweep's
    grid with 10% of its smallest tolerated push, then the GSN from the PRC's pushes."""

    acfg = AnalyzeConfig()
    fq_dir, prc_dir, gsn_dir = out / "floquet", out / "prc", out / "gsn"
    force, _ = push_force(acfg, sweep_dir)  # 10% of the finished sweep's smallest tolerated push
    run("floquet", fq_dir, analysis_fingerprint("floquet", cfg, weights, acfg), FLOQUET_FILES,
        lambda fp: floquet_stage(cfg, weights, fq_dir, acfg=acfg, workers=workers, stage_fp=fp))
    run("prc", prc_dir, analysis_fingerprint("prc", cfg, weights, acfg, force), PRC_FILES,
        lambda fp: prc_stage(cfg, weights, prc_dir, acfg=acfg, workers=workers, sweep_dir=sweep_dir, stage_fp=fp))
    run("gsn", gsn_dir, analysis_fingerprint("gsn", cfg, weights, acfg, force), GSN_FILES,
        lambda fp: gsn_stage(cfg, weights, gsn_dir, acfg=acfg, workers=workers, sweep_dir=sweep_dir, prc_dir=prc_dir,
                             stage_fp=fp))


def reproduce(cfg: Config, out: Path, workers: int, echo=print, progress_factory=None) -> dict:
    """learn -> walk with K = 0.2, 0.5, 0.8 -> push sweep -> stability analyses -> report, skipping stages that
    are up to date."""

    t_all = time.perf_counter()
    out = check_out(out)
    done: dict[str, str] = {}

    def run(name: str, folder: Path, fp: str, required: list[str], fn) -> None:
        check_out(folder, expect=required)
        with folder_lock(folder, fp):  # the check and the run under one lock
            if is_current(folder, fp, required):
                done[name] = "up to date"
                echo(f"{name:<10} up to date ({folder})")
                return
            t0 = time.perf_counter()
            fn(fp)
        done[name] = f"computed in {time.perf_counter() - t0:.1f} s"
        echo(f"{name:<10} {done[name]} ({folder})")

    learn_dir = out / "learn"
    run("learn", learn_dir, _stage_fp("learn", cfg, {"demo": sha256_file(demo_path(cfg))}), LEARN_FILES,
        lambda fp: learn_stage(cfg, learn_dir, stage_fp=fp))
    weights, inputs = weights_and_inputs(learn_dir / "weights.json", cfg)
    wsha = weights_key(weights)  # the numbers, not the file: a re-learned identical weight file keeps the walks
    for label, folder_name, ck in walk_runs(cfg):
        folder = out / folder_name
        prog, update = progress_factory(ck.sim.duration_s, f"walk {label}") if progress_factory else (None, None)

        def go(fp, ck=ck, folder=folder, prog=prog, update=update):
            if prog is None:
                walk_stage(ck, weights, inputs, folder, stage_fp=fp)
            else:
                with prog:
                    walk_stage(ck, weights, inputs, folder, progress=update, stage_fp=fp)

        run(f"walk {label}", folder, _stage_fp("walk", ck, {"weights": wsha}), WALK_FILES, go)
    sweep_dir = out / "sweep"
    run("sweep", sweep_dir, sweep_fingerprint(cfg, weights), SWEEP_FILES,
        lambda fp: sweep_stage(cfg, weights, inputs, sweep_dir, workers=workers, stage_fp=fp))
    analyses(cfg, weights, out, sweep_dir, workers, run)
    t0 = time.perf_counter()
    data = report_stage(out, out / "report")
    done["report"] = f"built in {time.perf_counter() - t0:.1f} s"
    echo(f"{'report':<10} {done['report']} ({out / 'report' / 'report.html'})")

    score = results_score(out, cfg)  # the score D of issue 11 and its terms
    for line in describe(score) if score else []:
        echo(line)
    return {"stages": done, "wall_time_s": time.perf_counter() - t_all, "report": data, "score": score}
