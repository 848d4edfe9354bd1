"""The pipeline's commands: learn, walk, perturb sweep, report, reproduce, inspect."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from bipedcli.cli.common import (
    CONTEXT,
    ConfigOpt,
    Echo,
    FigureFormatOpt,
    JsonOpt,
    QuietOpt,
    SetOpt,
    app,
    check_out_early,
    check_scheduler,
    run_sweep_like,
    sim_progress,
    user_errors,
)
from bipedcli.settings.config import check_stop_within, load_config


@app.command()
@user_errors
def learn(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    demo: Annotated[Optional[str], typer.Option(help="Demonstration file (CSV, OpenSim .mot, marker table, C3D, "
                                                     ".trc), or a walk of the robot (a `biped walk` output folder "
                                                     "or its timeseries.parquet: demo.walk); default: the bundled "
                                                     "Moore et al. (2015) recording.")] = None,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("results/learn"),
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Learn rhythmic DMP weights from a walking demonstration.

    Reads the recording, estimates the gait period (FFT power spectrum and
    autocorrelation), fits one DMP per joint (hip, knee, ankle when present) by locally weighted
    regression and writes weights.json, summary.json, config.yaml and learn.png.

    A walk of the robot is a demonstration too (the paper's Section 6 learned from a
    recording of its robot's successful walking): leg demo.walk.leg's measured angles
    from demo.walk.from_s on, phase 0 at the heel strikes the walk measured
    (steps.parquet); the bundled one is --demo robot_walk.
    """
    from bipedcli.runs.stages import LEARN_FILES, LEARN_KNOWN, demo_path, learn_stage

    say = Echo(as_json, quiet)
    cfg = load_config(config, list(set_ or []), {"demo.path": demo} if demo is not None else None)
    check_out_early(out, LEARN_FILES, LEARN_KNOWN)
    path = demo_path(cfg)
    s = learn_stage(cfg, out)
    pe = s["period_estimates"]
    ref = f", heel-strike reference {s['reference_stride_s']:.3f} s" if s["reference_stride_s"] else ""
    say(f"demo     {path} ({s['demo']['format']}, {s['demo']['duration_s']:.2f} s at {s['demo']['rate_hz']:.0f} Hz, "
        f"{s['n_cycles']:.1f} cycles)")
    say(f"period   {s['period_s']:.4f} s ({s['frequency_hz']:.4f} Hz): FFT {pe['fft']:.4f} s, "
        f"autocorrelation {pe['autocorrelation']:.4f} s{ref}")
    say(f"phase 0  heel strike from {s['heel_strike_source']}")
    for note in s["demo"].get("notes") or []:
        say(f"note     {note}")
    ankle = f", ankle {s['fit_nrmse']['ankle']:.4f}" if "ankle" in s["fit_nrmse"] else ""
    say(f"fit      {s['n_kernels']} kernels, {s['lwr_method']} LWR: NRMSE hip {s['fit_nrmse']['hip']:.4f}, "
        f"knee {s['fit_nrmse']['knee']:.4f}{ankle}")
    say(f"wrote    {out}/weights.json, summary.json, config.yaml, learn.png")
    for line in s.get("warnings") or []:
        say.warn(line)
    say.result(s)


def _say_walk(say, s: dict, out: Path, view: bool) -> None:
    """A walk's summary lines, then its warnings (on stderr)."""
    from bipedcli.experiments.walk import terrain_line, walk_warnings

    if view:
        say(f"viewer   {s.get('viewer', {}).get('stopped', 'closed')}")
    if s["fell"]:
        say(f"FELL     at t = {s['fall_time_s']:.2f} s ({s['fall_reason']}) after {s['n_steps']} steps")
    else:
        say(f"walked   {s['sim_time_s']:.1f} s without falling: {s['n_steps']} steps, "
            f"{s['mean_speed_m_s']:.3f} m/s, {s['distance_m']:.2f} m")
    if terrain_line(s):
        say(f"terrain  {terrain_line(s)}")
    if s["step_period_s"]:
        cv = "" if s["step_period_cv"] is None else f" (cv {s['step_period_cv']:.4f})"
        say(f"gait     step period {s['step_period_s']:.4f} s{cv}, "
            f"omega {s['omega_final_rad_s']:.3f} rad/s, pi/omega {s['pi_over_omega_s']:.4f} s")
    if not view:  # a viewed walk runs in real time
        say(f"speed    {s['sim_steps_per_s']:.0f} physics steps/s ({s['wall_time_s']:.1f} s wall)")
    say(f"wrote    {out}/summary.json, timeseries.parquet, steps.parquet, walk.rrd, filmstrip.png, walk.png")
    for line in walk_warnings(s):
        say.warn(line)


@app.command()
@user_errors
def walk(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    weights: Annotated[Optional[Path], typer.Option(help="weights.json from `biped learn`; default: learn from the "
                                                         "bundled demo now.")] = None,
    duration: Annotated[Optional[float], typer.Option(help="Simulated seconds (sim.duration_s).")] = None,
    seed: Annotated[Optional[int], typer.Option(min=0, help="Seed of the initial-posture perturbation (0 = none).")] = None,
    no_phase_reset: Annotated[bool, typer.Option("--no-phase-reset", help="Switch off phase resetting and frequency "
                                                 "adaptation (cpg.phase_reset, cpg.adaptation).")] = False,
    stop_at: Annotated[Optional[float], typer.Option("--stop-at", help="From this time (s) the CPG brings the robot "
                                                     "to rest standing (sim.stop_at_s); without --duration the walk "
                                                     "then lasts until at least this + 6 s.")] = None,
    fail_on_fall: Annotated[bool, typer.Option("--fail-on-fall", help="Exit with code 1 if the robot fell "
                                               "(for scripts; the outputs are written as usual).")] = False,
    view: Annotated[bool, typer.Option("--view", help="Watch the robot in MuJoCo's viewer, in real time (needs a "
                                       "display); the outputs are written as usual.")] = False,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("results/walk"),
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Simulate the biped (the bundled 5-link, or robot.model) in MuJoCo under the learned CPG.

    Starts from standing with a scripted first step; the CPG (one rhythmic DMP per
    joint on coupled oscillators) takes over at the first heel strike, with phase resetting
    and frequency adaptation at every heel strike. Writes summary.json,
    timeseries.parquet, steps.parquet, walk.rrd (open with `rerun walk.rrd`),
    filmstrip.png, walk.png and config.yaml.
    """
    from bipedcli.runs.stages import (
        WALK_FILES,
        WALK_KNOWN,
        walk_stage,
        weights_and_inputs,
    )

    say = Echo(as_json, quiet)
    values: dict = {}
    if duration is not None:
        values["sim.duration_s"] = duration
    if seed is not None:
        values["seed"] = seed
    if no_phase_reset:
        values.update({"cpg.phase_reset": False, "cpg.adaptation": False})
    if stop_at is not None:
        values["sim.stop_at_s"] = stop_at
    cfg = load_config(config, list(set_ or []), values)
    check_stop_within(cfg, duration)
    if duration is None and cfg.sim.stop_at_s is not None:
        from bipedcli.sim.loop import walk_duration

        cfg.sim.duration_s = walk_duration(cfg)
    check_out_early(out, WALK_FILES, WALK_KNOWN)
    run = None
    if view:
        from bipedcli.cli.viewer import check_display, view_walk

        check_display()
        run = view_walk
    w, inputs = weights_and_inputs(weights, cfg)
    prog, update = sim_progress(cfg.sim.duration_s, "walking", quiet or view)
    with prog:
        s = walk_stage(cfg, w, inputs, out, progress=update, run=run)
    _say_walk(say, s, out, view)
    say.result(s)
    if fail_on_fall and s["fell"]:
        raise typer.Exit(1)


perturb_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None, context_settings=CONTEXT,
                          help="Perturbation experiments: the paper's push test (sweep), the swing foot caught (stumble).")
app.add_typer(perturb_app, name="perturb")


@perturb_app.command("sweep")
@user_errors
def perturb_sweep(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    weights: Annotated[Optional[Path], typer.Option(help="weights.json from `biped learn`; default: learn from the "
                                                         "bundled demo now.")] = None,
    workers: Annotated[Optional[int], typer.Option(min=1, help="Worker processes (default: one per core).")] = None,
    scheduler: Annotated[Optional[str], typer.Option(help="Run on an existing Dask cluster, e.g. tcp://HOST:8786.")] = None,
    out: Annotated[Path, typer.Option(help="Output folder (also the resumable results store).")] = Path("results/sweep"),
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Push the walking robot at every reference phase, forward and backward, with and without phase resetting.

    Every trial forks from one snapshot of the converged gait; per phase the largest
    tolerated force is found by a coarse scan and bisection. Finished series are
    committed as they complete: re-running the same command resumes (or does
    nothing), a killed sweep loses at most the series in flight. Writes sweep.parquet,
    summary.json, sweep.png and config.yaml.
    """
    import os

    from bipedcli.runs.stages import (
        SWEEP_FILES,
        SWEEP_KNOWN,
        sweep_stage,
        weights_and_inputs,
    )

    say = Echo(as_json, quiet)
    cfg = load_config(config, list(set_ or []))
    check_out_early(out, SWEEP_FILES, SWEEP_KNOWN)
    if scheduler is not None:
        check_scheduler(scheduler)
    w, inputs = weights_and_inputs(weights, cfg)
    n_workers = workers or os.cpu_count() or 1
    summary = run_sweep_like(scheduler, quiet, lambda ex, update, label: sweep_stage(
        cfg, w, inputs, out, executor=ex, workers=n_workers, progress=update, label=label))
    say(f"sweep    {summary['series']} series, {summary['trials_run']} trials computed now "
        f"({summary['trials_total']} pushes in the table), {summary['wall_time_s']:.1f} s wall")
    survives = summary.get("unpushed_survives") or {}
    if not all(survives.values()):
        typer.echo(f"warning  without a push the robot does not keep walking in: "
                   f"{', '.join(k for k, v in survives.items() if not v)}", err=True)
    for key, r in summary["results"].items():
        say(f"{key:<26} max {r['max_force_n']:+6.1f} N at {r['max_at_phase_rad'][:3]}, "
            f"min {r['min_force_n']:+6.1f} N at {r['min_at_phase_rad'][:3]}")
    if summary.get("score"):
        from bipedcli.experiments.score import describe

        for line in describe(summary["score"]):
            say(line)
    say(f"wrote    {out}/sweep.parquet, summary.json, sweep.png, config.yaml (series/ is the store)")
    say.result(summary)


@app.command()
@user_errors
def report(
    results: Annotated[Optional[Path], typer.Option(help="Folder holding the stage outputs (learn/, walk_K*/, sweep/); "
                                                "default: results/reproduce (what biped reproduce writes) if it "
                                                "holds any, else results.")] = None,
    out: Annotated[Optional[Path], typer.Option(help="Output folder (default: RESULTS/report).")] = None,
    figure_format: FigureFormatOpt = "png",
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Build report.html (self-contained, figures embedded) and the figures as PNG from finished outputs.

    Runs no simulation. Puts every number of the paper's Section 5 beside ours, with
    Fig. 2-5, the push-tolerance curves, the assumptions read from the configs used
    and provenance. With only some stages present it builds a partial report that
    says what is missing.
    """
    from bipedcli.report.data import default_results
    from bipedcli.runs.stages import report_known, report_stage

    results = results if results is not None else default_results()
    out = out or results / "report"
    check_out_early(out, ["report.html", "report.json"], report_known)
    data = report_stage(results, out, figure_format=figure_format)
    say = Echo(as_json, quiet)
    say(f"report   {out / 'report.html'}")
    if data["missing"]:
        say("partial  missing: " + "; ".join(data["missing"]))
    for row in data["paper_vs_ours"]:
        ours = row["ours"]
        say(f"  {row['quantity']:<48} paper {row['paper']:>7}  ours "
            f"{'n/a' if ours is None else f'{ours:.3f}':>8}  ratio {row['ratio']}")
    say.result({"report": str(out / "report.html"), "missing": data["missing"], "skipped": data.get("skipped", []),
                "paper_vs_ours": data["paper_vs_ours"]})


@app.command()
@user_errors
def reproduce(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    quick: Annotated[bool, typer.Option("--quick", help="40 s walks, a 0.5 rad push grid searched to 0.25 N (the "
                                        "stumble too, scanned in 2 N steps) and quick stability analyses (a 1 rad PRC grid over 8 strides, without the "
                                        "eps2 and half-push checks, the walk check over 4 starts) instead of 150 s walks, the paper's 0.1 rad "
                                        "grid and the full analyses.")] = False,
    only: Annotated[Optional[list[str]], typer.Option("--only", metavar="STAGE", help="Run only these stages "
                                                      "(repeatable or a comma list): learn, walk, sweep, stumble, "
                                                      "floquet, prc, gsn, report; "
                                                      "the others' folders are used as they are.")] = None,
    skip: Annotated[Optional[list[str]], typer.Option("--skip", metavar="STAGE", help="Leave these stages out "
                                                      "(repeatable or a comma list), e.g. --skip prc,gsn.")] = None,
    workers: Annotated[Optional[int], typer.Option(min=1, help="Worker processes (default: one per core).")] = None,
    out: Annotated[Path, typer.Option(help="Output folder: one subfolder per stage.")] = Path("results/reproduce"),
    figure_format: FigureFormatOpt = "png",
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """The paper's Section 5 in one command: learn, walk with K = 0.2, 0.5, 0.8, push sweep, the stability
    analyses (Floquet multipliers, phase response curve, gait sensitivity norm), report; and the stumble
    sweep, the paper's future work (`biped perturb stumble`; leave it out with --skip stumble).

    Each stage writes its own folder under OUT; a stage whose config and inputs have
    not changed since its last run is not recomputed. All stages share one pool of
    worker processes.
    """
    import os

    from bipedcli.infra.pool import started_pool, stop_pool
    from bipedcli.runs.plan import WORKER_MODULES, selected, uses_pool

    n = workers or os.cpu_count() or 1
    stages = selected(only, skip)
    # the pool's workers start before the heavy imports below: they import while this process does
    pool = started_pool(n, WORKER_MODULES) if uses_pool(stages) else None
    try:
        from bipedcli.experiments.stability.options import analyze_config
        from bipedcli.infra.outputs import check_out
        from bipedcli.runs.reproduce import FULL, QUICK, QUICK_ANALYZE
        from bipedcli.runs.reproduce import reproduce as run_reproduce

        say = Echo(as_json, quiet)
        cfg = load_config(config, (QUICK if quick else FULL) + list(set_ or []))
        acfg = analyze_config(QUICK_ANALYZE if quick else {})
        out = check_out(out)  # before handing the pool over: reproduce shuts it down from there on
    except BaseException:
        if pool is not None:
            stop_pool(pool)
        raise
    res = run_reproduce(cfg, out, n, echo=say, stages=stages, analyze=acfg, figure_format=figure_format, pool=pool)
    say(f"done     in {res['wall_time_s']:.1f} s: open {out / 'report' / 'report.html'}")
    say.result(res)


@app.command("config")
@user_errors
def config_cmd(
    prefix: Annotated[Optional[str], typer.Argument(metavar="[KEY]", help="Only the keys under this one, e.g. cpg or "
                                                    "pd.kp_hip.")] = None,
    config: ConfigOpt = None,
    set_: SetOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Every config key: its value (the defaults, or --config/--set applied), unit, whether the paper gives it
    ("paper") or it is our assumption ("ours", with what the paper does not say), and what it does."""
    from dataclasses import asdict

    from bipedcli.infra.errors import BipedError
    from bipedcli.settings import keys as config_keys
    from bipedcli.settings.config import nearest_key

    cfg = load_config(config, list(set_ or []))
    rows = config_keys.keys(cfg, prefix or "")
    if not rows:
        near = nearest_key(prefix or "")
        raise BipedError(f"no config key {prefix!r}" + (f"; did you mean {near!r}?" if near else ""))
    say = Echo(as_json, False)
    for line in config_keys.table(rows):
        say(line)
    say.result({"keys": [asdict(r) for r in rows]})


@app.command()
@user_errors
def inspect(weights: Annotated[Path, typer.Argument(help="A weights.json written by `biped learn`.")],
            as_json: JsonOpt = False) -> None:
    """Validate a weight file and print what it holds."""
    from bipedcli.core.weights import load_weights

    w = load_weights(weights)
    prov = w.provenance
    say = Echo(as_json, False)
    say(f"weights  {weights} (format {w.format} v{w.version})")
    say(f"period   {w.period_s:.4f} s, omega {w.omega_rad_s:.3f} rad/s; phase 0 = {w.phase_zero} "
        f"({w.heel_strike_source})")
    say(f"dmp      {len(w.centres)} kernels, alpha_z {w.alpha_z:g}, beta_z {w.beta_z:g}, mu {w.mu:g}")
    for name, j in w.joints.items():
        say(f"{name:<8} y_m {j.y_m:+.3f} rad, fit NRMSE {j.fit_nrmse:.4f}")
    say(f"source   {prov.get('demo_path')} sha256 {str(prov.get('inputs', {}).get('demo'))[:12]}..., "
        f"bipedcli {prov.get('package_version')}, commit {prov.get('git_commit')}")
    say.result({"weights": str(weights), "format": w.format, "version": w.version, "period_s": w.period_s,
                "omega_rad_s": w.omega_rad_s, "n_kernels": len(w.centres), "heel_strike_source": w.heel_strike_source,
                "joints": {n: {"y_m_rad": j.y_m, "fit_nrmse": j.fit_nrmse} for n, j in w.joints.items()},
                "provenance": {k: v for k, v in prov.items() if k != "config"}})
