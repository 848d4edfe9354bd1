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
from .outputs import provenance, to_json, write_all, write_atomic
from .weights import WeightFile

STAGE_FILE = "stage.json"


def fingerprint(stage: str, cfg: Config, inputs: dict[str, str]) -> str:
    blob = json.dumps([stage, cfg.model_dump(mode="json"), inputs], sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def is_current(out: Path, fp: str, required: list[str]) -> bool:
    try:
        rec = json.loads((out / STAGE_FILE).read_text())
    except (OSError, json.JSONDecodeError):
        return False
    return rec.get("fingerprint") == fp and all((out / f).is_file() for f in required)


def mark(out: Path, fp: str) -> None:
    write_atomic(out / STAGE_FILE, to_json({"fingerprint": fp}))


def file_hash(path: Path) -> str:
    from .demonstration import file_sha256

    return file_sha256(path)


# --------------------------------------------------------------------------- learn
LEARN_FILES = ["weights.json", "summary.json", "config.yaml", "learn.png"]


def demo_path(cfg: Config) -> Path:
    from .paths import DEFAULT_DEMO

    return Path(cfg.demo.path) if cfg.demo.path else DEFAULT_DEMO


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
    from .sweep import Store, run_sweep, table

    summary = run_sweep(cfg, weights, out, executor=executor, workers=workers, progress=progress)
    summary["workers"] = label or workers
    summary["provenance"] = provenance(inputs)
    df = table(list(Store(out).done().values()))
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
SECTIONS = {"learn": ("demo", "period", "dmp", "lwr"), "walk": None, "sweep": None}


def _stage_fp(stage: str, cfg: Config, inputs: dict) -> str:
    keep = SECTIONS.get(stage)
    dump = cfg.model_dump(mode="json")
    if keep:
        dump = {k: dump[k] for k in keep}
    elif stage == "walk":
        dump.pop("sweep", None)
    elif stage == "sweep":  # the run length and logging of a walk do not change a sweep (cf. sweep.fingerprint)
        dump["sim"].pop("duration_s", None)
        dump["sim"].pop("log_every", None)
    blob = json.dumps([stage, dump, inputs], sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def reproduce(cfg: Config, out: Path, quick: bool, workers: int, echo=print, progress_factory=None) -> dict:
    """learn -> walk with K = 0.2, 0.5, 0.8 -> push sweep -> report, skipping stages that are up to date."""
    from .weights import load_weights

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
    run("learn", learn_dir, _stage_fp("learn", cfg, {"demo": file_hash(demo_path(cfg))}), LEARN_FILES,
        lambda: learn_stage(cfg, learn_dir))
    weights = load_weights(learn_dir / "weights.json")
    wsha = file_hash(learn_dir / "weights.json")
    inputs = {"weights": str(learn_dir / "weights.json"), "weights_sha256": wsha,
              "demo_sha256": weights.provenance.get("inputs", {}).get("demo")}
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
    run("sweep", sweep_dir, _stage_fp("sweep", cfg, {"weights": wsha}), SWEEP_FILES,
        lambda: sweep_stage(cfg, weights, inputs, sweep_dir, workers=workers))
    t0 = time.perf_counter()
    data = report_stage(out, out / "report")
    done["report"] = f"built in {time.perf_counter() - t0:.1f} s"
    echo(f"{'report':<10} {done['report']} ({out / 'report' / 'report.html'})")
    return {"stages": done, "wall_time_s": time.perf_counter() - t_all, "report": data}
