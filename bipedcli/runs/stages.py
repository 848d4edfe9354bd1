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
import os
import time
from pathlib import Path

from bipedcli.core.weights import WeightFile, load_weights
from bipedcli.experiments.sweep import fingerprint, run_sweep
from bipedcli.experiments.walk import (
    STEPS_FIELDS,
    artefacts,
    parquet_with_units,
    run_walk,
)
from bipedcli.graphics.plots import learn_figure, sweep_figure
from bipedcli.infra.files import check_input
from bipedcli.infra.outputs import (
    provenance,
    refuse_links,
    sha256_file,
    stage_guard,
    table_parquet,
    to_json,
    write_set,
)
from bipedcli.infra.paths import demo_source
from bipedcli.inputs.demonstration import file_sha256, load_demonstration
from bipedcli.inputs.learn import learn
from bipedcli.inputs.robot_walk import table_path
from bipedcli.report.data import REPORT_FILES, check_results, is_report_file
from bipedcli.report.report import build
from bipedcli.robot.model import dump_with_model, robot_inputs
from bipedcli.runs.records import STAGE_FILE, with_record
from bipedcli.settings.config import LEARN_SECTIONS, Config, config_to_yaml

# --------------------------------------------------------------------------- learn
LEARN_FILES = ["weights.json", "summary.json", "config.yaml", "learn.png"]
LEARN_KNOWN = LEARN_FILES + [STAGE_FILE]  # what a learn folder may hold (anything else: refused before computing)


def demo_path(cfg: Config) -> Path:
    """The config's demonstration file (a bundled one by its name; a walk folder: its time series)."""
    return table_path(demo_source(cfg.demo.path))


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
    path = check_input(demo_path(cfg), "demonstration file")
    lock_fp = stage_fp or _stage_fp("learn", cfg, {"demo": sha256_file(path)})
    with stage_guard(out, lock_fp, expect=LEARN_FILES, allowed=LEARN_KNOWN):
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
        }, stage_fp), known=LEARN_KNOWN)
    return summary


# --------------------------------------------------------------------------- walk
WALK_FILES = ["summary.json", "config.yaml", "timeseries.parquet", "steps.parquet", "walk.rrd", "filmstrip.png"]
WALK_KNOWN = WALK_FILES + ["walk.png", STAGE_FILE]
#: a study's walk with ``walk_files: summary`` (a subset of WALK_FILES)
WALK_SUMMARY_FILES = ["summary.json", "config.yaml", "steps.parquet"]


def walk_fp(cfg: Config, inputs: dict) -> str:
    return _stage_fp("walk", cfg, {"weights": inputs.get("weights_sha256") or inputs.get("demo_sha256")})


def walk_task(cfg_json: str, weights_json: str, keep: str = "all") -> tuple[dict, dict]:
    """A walk stage's files (bytes) and summary, computed in a worker; the caller writes them.
    ``keep``: the study's ``walk_files`` (summary: the steps table only, no recording or figures); "report":
    without walk.png (``biped reproduce``: its report draws those figures for every walk)."""

    cfg = Config.model_validate_json(cfg_json)
    weights = WeightFile.model_validate_json(weights_json)
    result = run_walk(cfg, weights)
    if keep == "summary":
        return {"steps.parquet": parquet_with_units(result.steps, STEPS_FIELDS)}, result.summary
    return dict(artefacts(result, figure=keep != "report")), result.summary


def walk_stage(cfg: Config, weights: WeightFile, inputs: dict, out: Path, progress=None,
               stage_fp: str | None = None, run=None) -> dict:
    """``run``: what simulates (default ``walk.run_walk``; ``viewer.view_walk`` for ``biped walk --view``)."""

    with stage_guard(out, stage_fp or walk_fp(cfg, inputs), expect=WALK_FILES, allowed=WALK_KNOWN):
        result = (run or run_walk)(cfg, weights, progress=progress)
        return write_walk(cfg, inputs, out, dict(artefacts(result)), result.summary, stage_fp)


def write_walk(cfg: Config, inputs: dict, out: Path, files: dict, summary: dict, stage_fp: str | None) -> dict:
    """A walk's files (``artefacts``) with its summary (provenance added) and config, written as one set."""
    summary["provenance"] = provenance({**inputs, **robot_inputs(cfg)})  # the robot: each config's own
    files.update({"summary.json": to_json(summary), "config.yaml": config_to_yaml(cfg)})
    write_set(out, with_record(files, stage_fp), known=WALK_KNOWN)
    return summary


# --------------------------------------------------------------------------- sweep
SWEEP_FILES = ["summary.json", "config.yaml", "sweep.parquet", "sweep.png"]
SWEEP_STORE = ("series", "store.json")  # the resumable store: carried over when the final files are swapped in
SWEEP_KNOWN = SWEEP_FILES + list(SWEEP_STORE) + [STAGE_FILE]


def sweep_stage(cfg: Config, weights: WeightFile, inputs: dict, out: Path, executor=None, workers: int = 1,
                progress=None, label: str | None = None, stage_fp: str | None = None,
                in_flight: int | None = None) -> dict:

    refuse_links(out, [SWEEP_STORE[0]])  # the store's series/ is written into: never through a link out of OUT
    with stage_guard(out, stage_fp or fingerprint(cfg, weights), expect=SWEEP_FILES, allowed=SWEEP_KNOWN):
        summary, df = run_sweep(cfg, weights, out, executor=executor, workers=workers, progress=progress,
                                in_flight=in_flight)
        return write_sweep(cfg, inputs, out, summary, df, stage_fp, label or workers)


def write_sweep(cfg: Config, inputs: dict, out: Path, summary: dict, df, stage_fp: str | None, workers,
                png: bytes | None = None) -> dict:
    """A sweep's summary (``workers`` and provenance added), config, table and figure (``png``, or drawn now),
    written as one set beside its store."""
    summary["workers"] = workers
    summary["provenance"] = provenance({**inputs, **robot_inputs(cfg)})  # the robot: each config's own
    write_set(out, with_record({"summary.json": to_json(summary), "config.yaml": config_to_yaml(cfg),
                                 "sweep.parquet": table_parquet(df), "sweep.png": png if png is not None else
                                 sweep_figure(df)}, stage_fp),
              keep=SWEEP_STORE, known=SWEEP_KNOWN)
    return summary


# --------------------------------------------------------------------------- report
def report_known(name: str) -> bool:
    """What a report folder may hold: its files, older reports' figures, the stage record."""
    return name in REPORT_FILES or name == STAGE_FILE or is_report_file(name)


def report_stage(results: Path, out: Path, stage_fp: str | None = None, figure_format: str = "png") -> dict:
    """report.html, report.json and the figures (as ``figure_format``: png, svg or pdf) from RESULTS into OUT."""
    check_results(results)
    fp = stage_fp or hashlib.sha256(os.fsencode(Path(results).resolve())).hexdigest()[:16]
    with stage_guard(out, fp, expect=["report.html", "report.json"], allowed=report_known):
        doc, figs, data = build(results, figure_format)
        files = dict(figs)
        files["report.html"] = doc
        files["report.json"] = to_json(data)
        older = [p.name for p in Path(out).iterdir() if is_report_file(p.name)] if Path(out).is_dir() else []
        write_set(out, with_record(files, stage_fp), known=REPORT_FILES + older + [STAGE_FILE])
    return data


# --------------------------------------------------------------------------- reproduce
def weights_key(weights: WeightFile) -> str:
    """The weights' numbers (their provenance, a time stamp among it, left out)."""
    w = weights.model_dump(mode="json")
    w.pop("provenance", None)
    return hashlib.sha256(json.dumps(w, sort_keys=True).encode()).hexdigest()[:16]


def _stage_fp(stage: str, cfg: Config, inputs: dict) -> str:
    """What a learn or walk stage depends on (the sweep's is ``sweep.fingerprint``)."""
    if stage == "learn":
        dump = cfg.model_dump(mode="json")
        dump = {k: dump[k] for k in LEARN_SECTIONS}
    else:
        dump = dump_with_model(cfg)  # the robot's model file is an input of a walk
        dump.pop("sweep", None)
        dump.pop("stumble", None)
    blob = json.dumps([stage, dump, inputs], sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]
