"""``biped perturb stumble``: the swing foot caught for a moment, swept over the reference phase and size."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from bipedcli.cli.commands import perturb_app
from bipedcli.cli.common import (
    ConfigOpt,
    Echo,
    JsonOpt,
    QuietOpt,
    SetOpt,
    check_out_early,
    check_scheduler,
    run_sweep_like,
    user_errors,
)
from bipedcli.settings.config import load_config


@perturb_app.command("stumble")
@user_errors
def perturb_stumble(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    weights: Annotated[Optional[Path], typer.Option(help="weights.json from `biped learn`; default: learn from the "
                                                         "bundled demo now.")] = None,
    push: Annotated[Optional[Path], typer.Option(help="A push sweep's folder (`biped perturb sweep --out`): its "
                                                      "curves are drawn beside the stumble's in stumble.png.")] = None,
    workers: Annotated[Optional[int], typer.Option(min=1, help="Worker processes (default: one per core).")] = None,
    scheduler: Annotated[Optional[str], typer.Option(help="Run on an existing Dask cluster, e.g. tcp://HOST:8786.")] = None,
    out: Annotated[Path, typer.Option(help="Output folder (also the resumable results store).")] = Path("results/stumble"),
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Stumble the walking robot at every reference phase, with and without phase resetting.

    What is applied where: at phi_ref = 0, sweep.phase_step_rad, ... rad, the swinging foot (the one foot off
    the ground by the heel-strike detector; with both down or both up, the leg the reference phase swings) is
    held back: a horizontal force against the walking direction (-x, in N) at the foot's site, on the body
    carrying the foot (biped5: the shank), for stumble.duration_s (default 0.1 s, as the paper's push).
    Per phase the largest tolerated force is found by a coarse scan in stumble.coarse_step_n steps up to
    stumble.force_max_n, then bisection to stumble.resolution_n (N); the table also gives it in body weights
    (the robot's mass times g). Survival, warm-up, grid and conditions are the push sweep's (sweep.*). The
    paper runs no stumble (its future work): every stumble.* key is our assumption (`biped config stumble`).
    Resumable like the push sweep. Writes stumble.parquet, summary.json, stumble.png and config.yaml.
    """
    import os

    from bipedcli.infra.errors import BipedError
    from bipedcli.runs.stages import weights_and_inputs
    from bipedcli.runs.stumble_stage import STUMBLE_FILES, STUMBLE_KNOWN, stumble_stage

    say = Echo(as_json, quiet)
    cfg = load_config(config, list(set_ or []))
    check_out_early(out, STUMBLE_FILES, STUMBLE_KNOWN)
    if scheduler is not None:
        check_scheduler(scheduler)
    if push is not None and not (push / "sweep.parquet").is_file():
        raise BipedError(f"--push {push}: no push sweep there (no sweep.parquet; run `biped perturb sweep --out {push}`)")
    w, inputs = weights_and_inputs(weights, cfg)
    summary = run_sweep_like(scheduler, quiet, lambda ex, update, label: stumble_stage(
        cfg, w, inputs, out, executor=ex, workers=workers or os.cpu_count() or 1, progress=update, label=label,
        push_dir=push))
    say(f"stumble  {summary['series']} series, {summary['trials_run']} trials computed now "
        f"({summary['trials_total']} stumbles in the table), {summary['wall_time_s']:.1f} s wall")
    survives = summary.get("unpushed_survives") or {}
    if not all(survives.values()):
        typer.echo(f"warning  without a stumble the robot does not keep walking in: "
                   f"{', '.join(k for k, v in survives.items() if not v)}", err=True)
    bw = summary["body_weight_n"]
    for cond, r in summary["tolerance"].items():
        say(f"{cond:<16} min {r['min_n']:5.2f} N ({r['min_bw']:.3f} bw) at {r['min_at_phase_rad'][:3]}, "
            f"mean {r['mean_n']:5.2f} N, max {r['max_n']:5.2f} N; foot in the air at {r['feet_in_air']} of "
            f"{r['n_phases']} phases")
    c = summary.get("comparison") or {}
    if c:
        say(f"resetting mean {c['mean_with_n']:.2f} N with, {c['mean_without_n']:.2f} N without; more at "
            f"{c['phases_with_more']}, less at {c['phases_with_less']}, equal (within {c['equal_within_n']:g} N) at "
            f"{c['phases_equal']} of "
            f"{c['n_phases']} phases (body weight {bw:.2f} N)")
    say(f"wrote    {out}/stumble.parquet, summary.json, stumble.png, config.yaml (series/ is the store)")
    say.result(summary)
