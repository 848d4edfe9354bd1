"""The stability analyses as stages: their outputs written as one set, with the stage record."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pandas as pd

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.stability.floquet import (
    FLOQUET_FILES,
    floquet_analysis,
    floquet_figure,
)
from bipedcli.experiments.stability.options import AnalyzeConfig
from bipedcli.experiments.stability.prc import (
    GSN_FILES,
    PRC_FILES,
    gsn_summary,
    prc_figure,
    prc_summary,
    push_force,
    push_responses,
)
from bipedcli.experiments.sweep import fingerprint
from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import read_text, regular
from bipedcli.infra.outputs import (
    provenance,
    stage_guard,
    table_parquet,
    to_json,
    write_set,
)
from bipedcli.robot.model import robot_inputs
from bipedcli.runs.records import STAGE_FILE, with_record
from bipedcli.settings.config import Config, config_to_yaml


# =========================================================================== stages
def analysis_fingerprint(kind: str, cfg: Config, weights: WeightFile, acfg: AnalyzeConfig, extra=None) -> str:
    """What an analysis depends on: the sweep's fingerprint of config and weights, the analysis settings."""

    blob = json.dumps([kind, fingerprint(cfg, weights), acfg.model_dump(mode="json"), extra], sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _write(out: Path, files: dict, names: list[str], stage_fp: str | None) -> None:
    write_set(out, with_record(files, stage_fp), known=names + [STAGE_FILE])


def floquet_stage(cfg: Config, weights: WeightFile, out: Path, executor=None, acfg: AnalyzeConfig | None = None,
                  workers: int | None = None, stage_fp: str | None = None, echo=None) -> dict:
    """``biped analyze floquet``: floquet.json, floquet.png, config.yaml in ``out``; returns floquet.json's content."""

    acfg = acfg or AnalyzeConfig()
    fp = stage_fp or analysis_fingerprint("floquet", cfg, weights, acfg)
    with stage_guard(out, fp, expect=FLOQUET_FILES, allowed=FLOQUET_FILES + [STAGE_FILE]):
        res = floquet_analysis(cfg, weights, acfg, executor, workers, echo)
        res["fingerprint"] = fp
        res["provenance"] = provenance(robot_inputs(cfg))
        _write(out, {"floquet.json": to_json(res), "floquet.png": floquet_figure(res),
                     "config.yaml": config_to_yaml(cfg)}, FLOQUET_FILES, stage_fp)
    return res


def prc_stage(cfg: Config, weights: WeightFile, out: Path, executor=None, acfg: AnalyzeConfig | None = None,
              workers: int | None = None, sweep_dir: Path | None = None, stage_fp: str | None = None,
              echo=None) -> dict:
    """``biped analyze prc``: prc.parquet, prc.png, prc.json, config.yaml; returns prc.json's content
    (the table too is in ``out``; ``gsn_stage(prc_dir=out)`` reuses it)."""

    acfg = acfg or AnalyzeConfig()
    force, _ = push_force(acfg, sweep_dir)
    fp = stage_fp or analysis_fingerprint("prc", cfg, weights, acfg, force)
    with stage_guard(out, fp, expect=PRC_FILES, allowed=PRC_FILES + [STAGE_FILE]):
        df, meta = push_responses(cfg, weights, acfg, executor, workers, sweep_dir, echo)
        summary = prc_summary(df, meta)
        summary["fingerprint"] = fp
        summary["provenance"] = provenance(robot_inputs(cfg))
        summary["gsn"] = gsn_summary(df, meta)
        _write(out, {"prc.parquet": table_parquet(df), "prc.png": prc_figure(df, summary),
                     "prc.json": to_json(summary), "config.yaml": config_to_yaml(cfg)}, PRC_FILES, stage_fp)
    return summary


def gsn_stage(cfg: Config, weights: WeightFile, out: Path, executor=None, acfg: AnalyzeConfig | None = None,
              workers: int | None = None, sweep_dir: Path | None = None, prc_dir: Path | None = None,
              stage_fp: str | None = None, echo=None) -> dict:
    """``biped analyze gsn``: gsn.json, config.yaml; from the pushes of a finished PRC of the same
    config, weights, settings and force in ``prc_dir`` if given, else its own."""


    acfg = acfg or AnalyzeConfig()
    force, _ = push_force(acfg, sweep_dir)
    fp_prc = analysis_fingerprint("prc", cfg, weights, acfg, force)
    fp = stage_fp or analysis_fingerprint("gsn", cfg, weights, acfg, force)
    with stage_guard(out, fp, expect=GSN_FILES, allowed=GSN_FILES + [STAGE_FILE]):
        res = None
        if prc_dir is not None:
            try:
                meta = json.loads(read_text(Path(prc_dir) / "prc.json"))
                df = pd.read_parquet(regular(Path(prc_dir) / "prc.parquet"))
            except (OSError, ValueError):
                raise BipedError(f"--prc {prc_dir}: no PRC results there (prc.json, prc.parquet)") from None
            if not isinstance(meta, dict):
                raise BipedError(f"--prc {prc_dir}: its prc.json is not a PRC's (not a JSON object)")
            if meta.get("fingerprint") != fp_prc:
                raise BipedError(f"--prc {prc_dir}: that PRC was computed with another config, weights, settings "
                                 "or force; run without --prc or with the same options")
            res = gsn_summary(df, meta)
            res["from"] = str(prc_dir)
        if res is None:
            df, meta = push_responses(cfg, weights, acfg, executor, workers, sweep_dir, echo)
            res = gsn_summary(df, meta)
        res["fingerprint"] = fp
        res["provenance"] = provenance(robot_inputs(cfg))
        _write(out, {"gsn.json": to_json(res), "config.yaml": config_to_yaml(cfg)}, GSN_FILES, stage_fp)
    return res
