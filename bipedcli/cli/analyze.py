"""`biped analyze floquet | prc | gsn` (registered on ``cli.app`` by the import at the bottom of cli.py).

The stability of the gait (issue 12, ``bipedcli.experiments.analyze``): Floquet multipliers of the stride
map, the phase response curve of the closed loop and the gait sensitivity norm, each with and
without phase resetting. Settings are options here or ``--set analyze.KEY=VALUE`` (the fields
of ``analyze.AnalyzeConfig``); every other ``--set`` goes to the config as usual.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from bipedcli.cli.common import (
    CONTEXT,
    ConfigOpt,
    Echo,
    JsonOpt,
    QuietOpt,
    SetOpt,
    app,
    check_out_early,
    user_errors,
)

analyze_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None, context_settings=CONTEXT,
                          help="Stability of the gait: Floquet multipliers, phase response curve, gait sensitivity "
                               "norm, with and without phase resetting.")
app.add_typer(analyze_app, name="analyze")

WeightsOpt = Annotated[Optional[Path], typer.Option(help="weights.json from `biped learn`; default: learn from the "
                                                         "bundled demo now.")]
WorkersOpt = Annotated[Optional[int], typer.Option(min=1, help="Worker processes (default: one per core; 1: none).")]
NoResetOpt = Annotated[bool, typer.Option("--no-phase-reset", help="The walk has phase resetting and frequency "
                                          "adaptation off (as `biped walk --no-phase-reset`): the no_phase_reset "
                                          "condition is that walk's own gait, at its own frequency (by default it "
                                          "is the phase-resetting gait with both switched off).")]
EpsOpt = Annotated[Optional[float], typer.Option(help="Finite-difference step, relative to max(|x_i|, 1) "
                                                 "(analyze.eps, default 1e-6).")]
Eps2Opt = Annotated[Optional[float], typer.Option(help="The second step of the check (analyze.eps2, default eps / 10).")]
ForceOpt = Annotated[Optional[float], typer.Option(help="Push force in N (analyze.prc_force_n; default "
                                                   "--force-fraction of the smallest tolerated push of --sweep, else "
                                                   "analyze.prc_default_force_n = 0.5 N).")]
FractionOpt = Annotated[Optional[float], typer.Option(help="Push force as a fraction of the smallest tolerated push "
                                                      "of --sweep (analyze.prc_force_fraction, default 0.1).")]
DurationOpt = Annotated[Optional[float], typer.Option(help="Push duration in s (analyze.prc_duration_s; default "
                                                      "sweep.push_duration_s).")]
StridesOpt = Annotated[Optional[int], typer.Option(help="Strides simulated after each push (analyze.prc_strides, "
                                                   "default 20; the asymptote is extrapolated).")]
PhaseStepOpt = Annotated[Optional[float], typer.Option(help="Phase grid step in rad (analyze.prc_phase_step_rad; "
                                                       "default sweep.phase_step_rad, the sweep's grid).")]
SweepOpt = Annotated[Optional[Path], typer.Option(help="A finished `biped perturb sweep` folder: its smallest "
                                                  "tolerated push sets the default force.")]


def _setup(config, set_, weights, no_phase_reset: bool, options: dict):
    """(cfg, weights, AnalyzeConfig) from the command's options."""
    from bipedcli.experiments.stability.options import (
        analyze_config,
        parse_analyze_sets,
    )
    from bipedcli.runs.stages import weights_and_inputs
    from bipedcli.settings.config import load_config

    rest, ours = parse_analyze_sets(set_)
    values = {"cpg.phase_reset": False, "cpg.adaptation": False} if no_phase_reset else None
    cfg = load_config(config, rest, values)
    ours.update({k: v for k, v in options.items() if v is not None})
    acfg = analyze_config(ours)
    w, _ = weights_and_inputs(weights, cfg)
    return cfg, w, acfg


@analyze_app.command("floquet")
@user_errors
def floquet(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    weights: WeightsOpt = None,
    no_phase_reset: NoResetOpt = False,
    eps: EpsOpt = None,
    eps2: Eps2Opt = None,
    workers: WorkersOpt = None,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("results/analyze/floquet"),
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Floquet multipliers of the gait, with and without phase resetting.

    The return map: the closed loop's state (robot without its horizontal position, CPG phases
    relative to phi_ref, omega_ref, r, every DMP's y and z) shortly after each left heel strike,
    to the same a stride later; its fixed point by Newton from the warm-up walk, its Jacobian by
    central differences (the strides run in parallel), for eps and eps2; a 5-stride self-check
    against the linear prediction. Writes floquet.json, floquet.png and config.yaml.
    """
    from bipedcli.experiments.stability.floquet import FLOQUET_FILES
    from bipedcli.runs.analyses import floquet_stage

    say = Echo(as_json, quiet)
    cfg, w, acfg = _setup(config, set_, weights, no_phase_reset, {"eps": eps, "eps2": eps2})
    check_out_early(out, FLOQUET_FILES, FLOQUET_FILES + ['stage.json'])
    res = floquet_stage(cfg, w, out, acfg=acfg, workers=workers, echo=say)
    for name, c in res["conditions"].items():
        if not c.get("walking", True):
            say(f"{name:<15} no walking gait: {c['error']}")
            continue
        if c.get("max_abs") is None:  # walks, but the self-check or the eps2 check refused the multipliers
            say(f"{name:<15} no multipliers: {c['error']}")
            continue
        lead = c["eigenvectors"][0]
        e2 = "not checked" if c["max_abs_eps2"] is None else f"{c['max_abs_eps2']:.4f}"
        say(f"{name:<15} max |lambda| {c['max_abs']:.4f} (eps2 {e2}), self-check "
            f"{c['selfcheck_rel_error']:.2%}; slowest mode: "
            + ", ".join(f"{d['name']} {d['weight']:.2f}" for d in lead["dominant"][:2])
            + ("" if c["stable"] else "  NOT STABLE")
            + ("" if c["newton"]["converged"] else f"  (Newton not converged: residual {c['newton']['residual']:.1e})"))
        if c["newton"].get("warning"):
            typer.echo(f"warning  {name}: {c['newton']['warning']}", err=True)
    say(f"time     {res['wall_time_s']:.1f} s ({res['workers']} workers)")
    say(f"wrote    {out}/floquet.json, floquet.png, config.yaml")
    say.result(res)


def _shift(c: dict, direction: str) -> str:
    """A condition's mean phase shift for one push direction, as the PRC command prints it."""
    m = (c.get(direction) or {}).get("mean_phase_shift_rad")
    return "n/a (every push fell)" if m is None else f"{m:+.4f} rad"


def _push_options(force, force_fraction, duration, strides, phase_step) -> dict:
    return {"prc_force_n": force, "prc_force_fraction": force_fraction, "prc_duration_s": duration,
            "prc_strides": strides, "prc_phase_step_rad": phase_step}


@analyze_app.command("prc")
@user_errors
def prc(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    weights: WeightsOpt = None,
    no_phase_reset: NoResetOpt = False,
    force: ForceOpt = None,
    force_fraction: FractionOpt = None,
    duration: DurationOpt = None,
    strides: StridesOpt = None,
    phase_step: PhaseStepOpt = None,
    sweep: SweepOpt = None,
    workers: WorkersOpt = None,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("results/analyze/prc"),
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Phase response curve of the closed loop, with and without phase resetting.

    A small push at each reference phase of the sweep's grid, forward and backward, from the
    converged gait; the asymptotic phase shift from the heel-strike times many strides later
    against an unpushed fork, and again under half the force (the linearity check). Writes
    prc.parquet, prc.png, prc.json (with the gait sensitivity norm of the same pushes) and config.yaml.
    """
    from bipedcli.experiments.stability.prc import PRC_FILES
    from bipedcli.runs.analyses import prc_stage

    say = Echo(as_json, quiet)
    cfg, w, acfg = _setup(config, set_, weights, no_phase_reset,
                          _push_options(force, force_fraction, duration, strides, phase_step))
    check_out_early(out, PRC_FILES, PRC_FILES + ['stage.json'])
    s = prc_stage(cfg, w, out, acfg=acfg, workers=workers, sweep_dir=sweep, echo=say)
    for name, c in s["conditions"].items():
        if not c.get("walking", True):
            say(f"{name:<15} no walking gait: {c['error']}")
            continue
        lin = "n/a (no asymptotic shift)" if c["linearity_rel_error"] is None else f"{c['linearity_rel_error']:.1%}"
        say(f"{name:<15} mean shift forward {_shift(c, 'forward')}, backward {_shift(c, 'backward')}; "
            f"next stride max {c['max_abs_phase_shift_next_rad']:.4f} "
            f"rad; linearity {lin}; GSN {s['gsn'][name]:.4g}")
    say(f"push     {s['force_n']:.3g} N for {s['duration_s']:g} s ({s['force_source']}), {s['phases']} phases, "
        f"{s['strides']} strides")
    say(f"time     {s['wall_time_s']:.1f} s ({s['workers']} workers)")
    say(f"wrote    {out}/prc.parquet, prc.png, prc.json, config.yaml")
    say.result(s)


@analyze_app.command("gsn")
@user_errors
def gsn(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    weights: WeightsOpt = None,
    no_phase_reset: NoResetOpt = False,
    force: ForceOpt = None,
    force_fraction: FractionOpt = None,
    duration: DurationOpt = None,
    strides: StridesOpt = None,
    phase_step: PhaseStepOpt = None,
    sweep: SweepOpt = None,
    prc_dir: Annotated[Optional[Path], typer.Option("--prc", help="A finished `biped analyze prc` folder of the same "
                                                    "config and options: its pushes are used (nothing simulated).")] = None,
    workers: WorkersOpt = None,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("results/analyze/gsn"),
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Gait sensitivity norm (Hobbelen and Wisse 2007) for the push, with and without phase resetting.

    Step time and step length are the gait indicators: sqrt(sum over all later steps of their
    squared deviations from an unpushed fork) per unit impulse, RMS over the phase grid and both
    directions (the PRC's pushes). Writes gsn.json and config.yaml.
    """
    from bipedcli.experiments.stability.prc import GSN_FILES
    from bipedcli.runs.analyses import gsn_stage

    say = Echo(as_json, quiet)
    cfg, w, acfg = _setup(config, set_, weights, no_phase_reset,
                          _push_options(force, force_fraction, duration, strides, phase_step))
    check_out_early(out, GSN_FILES, GSN_FILES + ['stage.json'])
    s = gsn_stage(cfg, w, out, acfg=acfg, workers=workers, sweep_dir=sweep, prc_dir=prc_dir, echo=say)
    for name in ("phase_reset", "no_phase_reset"):
        d = s["detail"][name]
        if s[name] is None:
            say(f"{name:<15} no walking gait: {d.get('error')}")
            continue
        say(f"{name:<15} GSN {s[name]:.4g} {s['units']} (max {d['max']:.4g} at {d['max_at_phase_rad']:g} rad; "
            f"half-force check {d['linearity_rel_error']:.1%})")
    say(f"wrote    {out}/gsn.json, config.yaml")
    say.result(s)
