"""The ``biped`` command line: learn -> walk -> perturb sweep -> report.

Every command takes ``--config FILE`` (YAML; default ``configs/default.yaml``) and
repeatable ``--set section.key=value`` overrides, writes the resolved config and
provenance into its output folder, and turns bad input into one line on stderr
and exit code 2.
"""

from __future__ import annotations

import functools
import sys
import time
from pathlib import Path
from typing import Annotated, Optional

import typer

from .config import load_config
from .errors import BipedError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    help="Learn biped walking from a human demonstration with rhythmic DMPs and test it in MuJoCo "
         "(Nakanishi et al. 2004). Start with `biped learn`.",
)

ConfigOpt = Annotated[Optional[Path], typer.Option("--config", "-c", help="YAML config (default: configs/default.yaml).")]
SetOpt = Annotated[Optional[list[str]], typer.Option("--set", "-s", metavar="KEY=VALUE",
                                                     help="Override one config key, e.g. --set dmp.n_kernels=40 (repeatable).")]


def _version(value: bool) -> None:
    if value:
        from . import __version__

        typer.echo(f"bipedcli {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                                help="Print the version and exit.")] = False) -> None:
    """Learn biped walking from a human demonstration and test it in MuJoCo."""


def _fail(msg: str, code: int = 2) -> None:
    typer.echo(f"error: {msg}", err=True)
    raise typer.Exit(code)


def user_errors(fn):
    """Turn BipedError into one line and exit code 2; Ctrl-C into exit 130."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except BipedError as exc:
            _fail(str(exc))
        except KeyboardInterrupt:
            _fail("interrupted", 130)

    return wrapper


@app.command()
@user_errors
def learn(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    demo: Annotated[Optional[Path], typer.Option(help="Demonstration file (CSV, OpenSim .mot or marker table); "
                                                      "default: the bundled Moore et al. (2015) recording.")] = None,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("results/learn"),
) -> None:
    """Learn rhythmic DMP weights from a walking demonstration.

    Reads the recording, estimates the gait period (FFT power spectrum and
    autocorrelation), fits one DMP per joint (hip, knee) by locally weighted
    regression and writes weights.json, summary.json, config.yaml and learn.png.
    """
    from .stages import demo_path, learn_stage

    overrides = list(set_ or [])
    if demo is not None:
        overrides.append(f"demo.path={demo}")
    cfg = load_config(config, overrides)
    path = demo_path(cfg)
    s = learn_stage(cfg, out)
    pe = s["period_estimates"]
    ref = f", heel-strike reference {s['reference_stride_s']:.3f} s" if s["reference_stride_s"] else ""
    typer.echo(f"demo     {path} ({s['demo']['format']}, {s['demo']['duration_s']:.2f} s at {s['demo']['rate_hz']:.0f} Hz, "
               f"{s['n_cycles']:.1f} cycles)")
    typer.echo(f"period   {s['period_s']:.4f} s ({s['frequency_hz']:.4f} Hz): FFT {pe['fft']:.4f} s, "
               f"autocorrelation {pe['autocorrelation']:.4f} s{ref}")
    typer.echo(f"phase 0  heel strike from {s['heel_strike_source']}")
    typer.echo(f"fit      {s['n_kernels']} kernels, {s['lwr_method']} LWR: NRMSE hip {s['fit_nrmse']['hip']:.4f}, "
               f"knee {s['fit_nrmse']['knee']:.4f}")
    typer.echo(f"wrote    {out}/weights.json, summary.json, config.yaml, learn.png")


def _rich_progress(*columns):
    """A transient rich progress bar on stderr, shown only on a terminal."""
    from rich.console import Console
    from rich.progress import Progress

    console = Console(stderr=True)
    return Progress(*columns, console=console, transient=True, disable=not console.is_terminal)


def _progress(total: float, label: str):
    """A rich progress bar over simulated seconds; returns (context manager, callback)."""
    from rich.progress import BarColumn, TextColumn, TimeRemainingColumn

    prog = _rich_progress(TextColumn(label), BarColumn(), TextColumn("{task.completed:.1f}/{task.total:.0f} s sim"),
                          TimeRemainingColumn())
    task = prog.add_task(label, total=total)
    return prog, lambda t: prog.update(task, completed=min(t, total))


@app.command()
@user_errors
def walk(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    weights: Annotated[Optional[Path], typer.Option(help="weights.json from `biped learn`; default: learn from the "
                                                         "bundled demo now.")] = None,
    duration: Annotated[Optional[float], typer.Option(help="Simulated seconds (sim.duration_s).")] = None,
    seed: Annotated[Optional[int], typer.Option(help="Seed of the initial-posture perturbation (0 = none).")] = None,
    no_phase_reset: Annotated[bool, typer.Option("--no-phase-reset", help="Switch off phase resetting and frequency "
                                                 "adaptation (cpg.phase_reset, cpg.adaptation).")] = False,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("results/walk"),
) -> None:
    """Simulate the 5-link biped in MuJoCo under the learned CPG.

    Starts from standing with a scripted first step; the CPG (four rhythmic DMPs on
    coupled oscillators) takes over at the first heel strike, with phase resetting
    and frequency adaptation at every heel strike. Writes summary.json,
    timeseries.parquet, steps.parquet, walk.rrd (open with `rerun walk.rrd`),
    filmstrip.png, walk.png and config.yaml.
    """
    from .stages import walk_stage, weights_and_inputs

    overrides = list(set_ or [])
    if duration is not None:
        overrides.append(f"sim.duration_s={duration}")
    if seed is not None:
        overrides.append(f"seed={seed}")
    if no_phase_reset:
        overrides += ["cpg.phase_reset=false", "cpg.adaptation=false"]
    cfg = load_config(config, overrides)
    w, inputs = weights_and_inputs(weights, cfg)
    prog, update = _progress(cfg.sim.duration_s, "walking")
    with prog:
        s = walk_stage(cfg, w, inputs, out, progress=update)
    if s["fell"]:
        typer.echo(f"FELL     at t = {s['fall_time_s']:.2f} s ({s['fall_reason']}) after {s['n_steps']} steps")
    else:
        typer.echo(f"walked   {s['sim_time_s']:.1f} s without falling: {s['n_steps']} steps, "
                   f"{s['mean_speed_m_s']:.3f} m/s, {s['distance_m']:.2f} m")
    if s["step_period_s"]:
        cv = "" if s["step_period_cv"] is None else f" (cv {s['step_period_cv']:.4f})"
        typer.echo(f"gait     step period {s['step_period_s']:.4f} s{cv}, "
                   f"omega {s['omega_final_rad_s']:.3f} rad/s, pi/omega {s['pi_over_omega_s']:.4f} s")
    typer.echo(f"speed    {s['sim_steps_per_s']:.0f} physics steps/s ({s['wall_time_s']:.1f} s wall)")
    typer.echo(f"wrote    {out}/summary.json, timeseries.parquet, steps.parquet, walk.rrd, filmstrip.png, walk.png")


def _sweep_progress():
    """Series done, trials per second and time left."""
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeRemainingColumn

    prog = _rich_progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TextColumn("series"),
                          TextColumn("{task.fields[rate]}"), TimeRemainingColumn())
    task = prog.add_task("sweep", total=None, rate="")
    t0 = time.perf_counter()

    def update(done: int, total: int, trials: int) -> None:
        rate = trials / max(time.perf_counter() - t0, 1e-9)
        prog.update(task, completed=done, total=total, rate=f"{rate:.1f} trials/s")

    return prog, update


perturb_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None,
                          help="Perturbation experiments (the paper's push test).")
app.add_typer(perturb_app, name="perturb")


def _dask_client(scheduler: str | None):
    """A Dask client for --scheduler, else None (the sweep then makes its own process pool)."""
    if scheduler is None:
        return None
    try:
        from distributed import Client
    except ImportError:
        raise BipedError("--scheduler needs dask: pip install \".[dask]\"") from None
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise BipedError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    return client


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
) -> None:
    """Push the walking robot at every reference phase, forward and backward, with and without phase resetting.

    Every trial forks from one snapshot of the converged gait; per phase the largest
    tolerated force is found by a coarse scan and bisection. Finished series are
    committed as they complete: re-running the same command resumes (or does
    nothing), a killed sweep loses at most the series in flight. Writes sweep.parquet,
    summary.json, sweep.png and config.yaml.
    """
    import os

    from .stages import sweep_stage, weights_and_inputs

    cfg = load_config(config, list(set_ or []))
    w, inputs = weights_and_inputs(weights, cfg)
    n_workers = workers or os.cpu_count() or 1
    client = _dask_client(scheduler)
    prog, update = _sweep_progress()
    try:
        with prog:
            summary = sweep_stage(cfg, w, inputs, out, executor=client.get_executor() if client else None,
                                  workers=n_workers, progress=update, label=f"dask {scheduler}" if client else None)
    finally:
        if client is not None:
            client.close()
    typer.echo(f"sweep    {summary['series']} series, {summary['trials_run']} trials computed now "
               f"({summary['trials_total']} pushes in the table), {summary['wall_time_s']:.1f} s wall")
    survives = summary.get("unpushed_survives") or {}
    if not all(survives.values()):
        typer.echo(f"warning  without a push the robot does not keep walking in: "
                   f"{', '.join(k for k, v in survives.items() if not v)}")
    for key, r in summary["results"].items():
        typer.echo(f"{key:<26} max {r['max_force_n']:+6.1f} N at {r['max_at_phase_rad'][:3]}, "
                   f"min {r['min_force_n']:+6.1f} N at {r['min_at_phase_rad'][:3]}")
    typer.echo(f"wrote    {out}/sweep.parquet, summary.json, sweep.png, config.yaml (series/ is the store)")


@app.command()
@user_errors
def report(
    results: Annotated[Path, typer.Option(help="Folder holding the stage outputs (learn/, walk_K*/, sweep/).")] = Path("results"),
    out: Annotated[Optional[Path], typer.Option(help="Output folder (default: RESULTS/report).")] = None,
) -> None:
    """Build report.html (self-contained, figures embedded) and the figures as PNG from finished outputs.

    Runs no simulation. Puts every number of the paper's Section 5 beside ours, with
    Fig. 2-5, the push-tolerance curves, the assumptions read from the configs used
    and provenance. With only some stages present it builds a partial report that
    says what is missing.
    """
    from .stages import report_stage

    out = out or results / "report"
    data = report_stage(results, out)
    typer.echo(f"report   {out / 'report.html'}")
    if data["missing"]:
        typer.echo("partial  missing: " + "; ".join(data["missing"]))
    for row in data["paper_vs_ours"]:
        ours = row["ours"]
        typer.echo(f"  {row['quantity']:<48} paper {row['paper']:>7}  ours "
                   f"{'n/a' if ours is None else f'{ours:.3f}':>8}  ratio {row['ratio']}")


@app.command()
@user_errors
def reproduce(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    quick: Annotated[bool, typer.Option("--quick", help="40 s walks and a 0.5 rad push grid (a few minutes at most) "
                                        "instead of 150 s walks and the paper's 0.1 rad grid.")] = False,
    workers: Annotated[Optional[int], typer.Option(min=1, help="Sweep worker processes (default: one per core).")] = None,
    out: Annotated[Path, typer.Option(help="Output folder: one subfolder per stage.")] = Path("results/reproduce"),
) -> None:
    """The paper's Section 5 in one command: learn, walk with K = 0.2, 0.5, 0.8, push sweep, report.

    Each stage writes its own folder under OUT; a stage whose config and inputs have
    not changed since its last run is not recomputed.
    """
    import os

    from .stages import FULL, QUICK, reproduce as run_reproduce

    cfg = load_config(config, (QUICK if quick else FULL) + list(set_ or []))
    res = run_reproduce(cfg, out, workers or os.cpu_count() or 1, echo=typer.echo,
                        progress_factory=_progress)
    typer.echo(f"done     in {res['wall_time_s']:.1f} s: open {out / 'report' / 'report.html'}")


@app.command()
@user_errors
def inspect(weights: Annotated[Path, typer.Argument(help="A weights.json written by `biped learn`.")]) -> None:
    """Validate a weight file and print what it holds."""
    from .weights import load_weights

    w = load_weights(weights)
    prov = w.provenance
    typer.echo(f"weights  {weights} (format {w.format} v{w.version})")
    typer.echo(f"period   {w.period_s:.4f} s, omega {w.omega_rad_s:.3f} rad/s; phase 0 = {w.phase_zero} "
               f"({w.heel_strike_source})")
    typer.echo(f"dmp      {len(w.centres)} kernels, alpha_z {w.alpha_z:g}, beta_z {w.beta_z:g}, mu {w.mu:g}")
    for name, j in w.joints.items():
        typer.echo(f"{name:<8} y_m {j.y_m:+.3f} rad, fit NRMSE {j.fit_nrmse:.4f}")
    typer.echo(f"source   {prov.get('demo_path')} sha256 {str(prov.get('inputs', {}).get('demo'))[:12]}..., "
               f"bipedcli {prov.get('package_version')}, commit {prov.get('git_commit')}")


def main() -> None:
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
