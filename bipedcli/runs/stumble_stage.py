"""The stumble sweep as a stage (``biped perturb stumble``, ``biped reproduce``'s stumble stage): the sweep's
store and lock, then stumble.parquet, summary.json, stumble.png and config.yaml written as one set."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.stumble import fingerprint, run_stumble
from bipedcli.graphics.stumble_plot import stumble_figure
from bipedcli.infra.files import regular
from bipedcli.infra.outputs import provenance, stage_guard, table_parquet, to_json, write_set
from bipedcli.robot.model import robot_inputs
from bipedcli.runs.records import STAGE_FILE, with_record
from bipedcli.runs.stages import SWEEP_STORE
from bipedcli.settings.config import Config, config_to_yaml

STUMBLE_FILES = ["summary.json", "config.yaml", "stumble.parquet", "stumble.png"]
#: sweep.parquet: the series machinery's table while the stumble sweep runs (replaced by stumble.parquet)
STUMBLE_KNOWN = STUMBLE_FILES + list(SWEEP_STORE) + [STAGE_FILE, "sweep.parquet", "sweep.png"]


def push_table(push_dir: Path | None):
    """The push sweep's table beside the stumble (its figure's left panel), or None."""
    if push_dir is None:
        return None
    try:
        return pd.read_parquet(regular(Path(push_dir) / "sweep.parquet"))
    except Exception:  # noqa: BLE001  (no push sweep, or a damaged one: the stumble's figure alone)
        return None


def stumble_stage(cfg: Config, weights: WeightFile, inputs: dict, out: Path, executor=None, workers: int = 1,
                  progress=None, label: str | None = None, stage_fp: str | None = None,
                  in_flight: int | None = None, push_dir: Path | None = None) -> dict:
    fp = stage_fp or fingerprint(cfg, weights)
    with stage_guard(out, fp, expect=STUMBLE_FILES, allowed=STUMBLE_KNOWN):
        summary, df = run_stumble(cfg, weights, out, executor=executor, workers=workers, progress=progress,
                                  in_flight=in_flight)
        summary["workers"] = label or workers
        summary["provenance"] = provenance({**inputs, **robot_inputs(cfg)})
        fig = stumble_figure(df, push_table(push_dir), summary["body_weight_n"], cfg.stumble.duration_s)
        write_set(out, with_record({"summary.json": to_json(summary), "config.yaml": config_to_yaml(cfg),
                                    "stumble.parquet": table_parquet(df), "stumble.png": fig}, stage_fp),
                  keep=SWEEP_STORE, known=STUMBLE_KNOWN)
    return summary
