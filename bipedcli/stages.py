"""The pipeline's stages as functions (config in, output folder written): used by the CLI and by reproduce.

Each stage computes everything first and then writes its files, each atomically;
each returns its summary (dict) and leaves ``stage.json`` (the fingerprint of its
config and inputs) so that ``biped reproduce`` can skip an unchanged stage.
"""

from __future__ import annotations

import hashlib
import io
import json
import time
from pathlib import Path

from .config import Config, config_to_yaml
from .demonstration import file_sha256
from .outputs import provenance, to_json, write_all, write_atomic
from .weights import WeightFile

STAGE_FILE = "stage.json"


def is_current(out: Path, fp: str, required: list[str]) -> bool:
    try:
        rec = json.loads((out / STAGE_FILE).read_text())
    except (OSError, json.JSONDecodeError):
        return False
    return rec.get("fingerprint") == fp and all((out / f).is_file() for f in required)


def mark(out: Path, fp: str) -> None:
    write_atomic(out / STAGE_FILE, to_json({"fingerprint": fp}))


# --------------------------------------------------------------------------- learn
LEARN_FILES = ["weights.json", "summary.json", "config.yaml", "learn.png"]


def demo_path(cfg: Config) -> Path:
    from .paths import DEFAULT_DEMO

    return Path(cfg.demo.path) if cfg.demo.path else DEFAULT_DEMO


def weights_and_inputs(path: Path | None, cfg: Config) -> tuple[WeightFile, dict]:
    """The weight file at ``path`` (or weights learned now from the config's demo) and the input hashes."""
    from .weights import load_weights

    if path is not None:
        w = load_weights(path)
        return w, {"weights": str(path), "weights_sha256": file_sha256(path),
                   "demo_sha256": w.provenance.get("inputs", {}).get("demo")}
    from .demonstration import load_demonstration
    from .learn import learn

    demo = demo_path(cfg)
    w = learn(cfg, load_demonstration(demo, cfg.demo)).weights
    return w, {"weights": f"learned from {demo}", "demo_sha256": w.provenance["inputs"]["demo"]}


def learn_stage(cfg: Config, out: Path) -> dict:
    from .demonstration import load_demonstration
    from .learn import learn
    from .plots import learn_figure

    path = demo_path(cfg)
    t0 = time.perf_counter()
    result = learn(cfg, load_demonstration(path, cfg.demo))
    summary = dict(result.summary)
    summary["wall_time_s"] = time.perf_counter() - t0
    summary["provenance"] = {k: v for k, v in result.weights.provenance.items() if k != "config"}
    write_all(out, {
        "weights.json": result.weights.model_dump_json(indent=1) + "\n",
        "summary.json": to_json(summary),
        "config.yaml": config_to_yaml(cfg),
        "learn.png": learn_figure(result),
    })
    return summary


# --------------------------------------------------------------------------- walk
WALK_FILES = ["summary.json", "config.yaml", "timeseries.parquet", "steps.parquet", "walk.rrd", "filmstrip.png"]


def walk_stage(cfg: Config, weights: WeightFile, inputs: dict, out: Path, progress=None) -> dict:
    from .walk import artefacts, run_walk

    result = run_walk(cfg, weights, progress=progress)
    files = artefacts(result)
    s = result.summary
    s["provenance"] = provenance(inputs)
    buf_ts, buf_steps = io.BytesIO(), io.BytesIO()
    result.timeseries.to_parquet(buf_ts, index=False)
    result.steps.to_parquet(buf_steps, index=False)
    files.update({"summary.json": to_json(s), "config.yaml": config_to_yaml(cfg),
                  "timeseries.parquet": buf_ts.getvalue(), "steps.parquet": buf_steps.getvalue()})
    write_all(out, files)
    return s


# --------------------------------------------------------------------------- sweep
SWEEP_FILES = ["summary.json", "config.yaml", "sweep.parquet", "sweep.png"]


def sweep_stage(cfg: Config, weights: WeightFile, inputs: dict, out: Path, executor=None, workers: int = 1,
                progress=None, label: str | None = None) -> dict:
    from .plots import sweep_figure
    from .sweep import run_sweep

    summary, df = run_sweep(cfg, weights, out, executor=executor, workers=workers, progress=progress)
    summary["workers"] = label or workers
    summary["provenance"] = provenance(inputs)
    write_all(out, {"summary.json": to_json(summary), "config.yaml": config_to_yaml(cfg),
                    "sweep.png": sweep_figure(df)})
    return summary


# --------------------------------------------------------------------------- report
def report_stage(results: Path, out: Path) -> dict:
    from .report import build

    doc, figs, data = build(results)
    files = dict(figs)
    files["report.html"] = doc
    files["report.json"] = to_json(data)
    write_all(out, files)
    return data


# --------------------------------------------------------------------------- reproduce
GAINS = (0.2, 0.5, 0.8)  # the paper's K of Fig. 5
FULL = ["sim.duration_s=150"]  # K = 0.2 needs about 250 steps to converge
QUICK = ["sim.duration_s=40", "sweep.phase_step_rad=0.5"]
LEARN_SECTIONS = ("demo", "period", "dmp", "lwr")


def _stage_fp(stage: str, cfg: Config, inputs: dict) -> str:
    """What a learn or walk stage depends on (the sweep's is ``sweep.fingerprint``)."""
    dump = cfg.model_dump(mode="json")
    if stage == "learn":
        dump = {k: dump[k] for k in LEARN_SECTIONS}
    else:
        dump.pop("sweep", None)
    blob = json.dumps([stage, dump, inputs], sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def reproduce(cfg: Config, out: Path, workers: int, echo=print, progress_factory=None) -> dict:
    """learn -> walk with K = 0.2, 0.5, 0.8 -> push sweep -> report, skipping stages that are up to date."""
    from .sweep import fingerprint as sweep_fingerprint

    t_all = time.perf_counter()
    done: dict[str, str] = {}

    def run(name: str, folder: Path, fp: str, required: list[str], fn) -> None:
        if is_current(folder, fp, required):
            done[name] = "up to date"
            echo(f"{name:<10} up to date ({folder})")
            return
        t0 = time.perf_counter()
        fn()
        mark(folder, fp)
        done[name] = f"computed in {time.perf_counter() - t0:.1f} s"
        echo(f"{name:<10} {done[name]} ({folder})")

    learn_dir = out / "learn"
    run("learn", learn_dir, _stage_fp("learn", cfg, {"demo": file_sha256(demo_path(cfg))}), LEARN_FILES,
        lambda: learn_stage(cfg, learn_dir))
    weights, inputs = weights_and_inputs(learn_dir / "weights.json", cfg)
    wsha = inputs["weights_sha256"]
    for k in GAINS:
        ck = cfg.model_copy(deep=True)
        ck.cpg.adaptation_gain = k
        folder = out / f"walk_K{k:g}"
        prog, update = progress_factory(ck.sim.duration_s, f"walk K={k:g}") if progress_factory else (None, None)

        def go(ck=ck, folder=folder, prog=prog, update=update):
            if prog is None:
                walk_stage(ck, weights, inputs, folder)
            else:
                with prog:
                    walk_stage(ck, weights, inputs, folder, progress=update)

        run(f"walk K={k:g}", folder, _stage_fp("walk", ck, {"weights": wsha}), WALK_FILES, go)
    sweep_dir = out / "sweep"
    run("sweep", sweep_dir, sweep_fingerprint(cfg, weights), SWEEP_FILES,
        lambda: sweep_stage(cfg, weights, inputs, sweep_dir, workers=workers))
    t0 = time.perf_counter()
    data = report_stage(out, out / "report")
    done["report"] = f"built in {time.perf_counter() - t0:.1f} s"
    echo(f"{'report':<10} {done['report']} ({out / 'report' / 'report.html'})")
    return {"stages": done, "wall_time_s": time.perf_counter() - t_all, "report": data}
