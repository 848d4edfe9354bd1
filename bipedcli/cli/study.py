"""`biped study` and `biped calibrate` (registered on ``cli.app`` by the import at the bottom of cli.py)."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Annotated, Optional

import typer

from bipedcli.cli.common import (
    ConfigOpt,
    Echo,
    JsonOpt,
    QuietOpt,
    SetOpt,
    app,
    check_out_early,
    check_scheduler,
    dask_client,
    rich_progress,
    user_errors,
)
from bipedcli.infra.errors import BipedError

WorkersOpt = Annotated[Optional[int], typer.Option(min=1, help="Worker processes (default: one per core).")]
SchedulerOpt = Annotated[Optional[str], typer.Option(help="Run on an existing Dask cluster, e.g. tcp://HOST:8786.")]


def _study_progress(quiet: bool = False):
    """Stages (walks and sweeps) done, push series done, trials per second, time left."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeRemainingColumn,
    )

    prog = rich_progress(TextColumn("study"), BarColumn(), MofNCompleteColumn(), TextColumn("stages"),
                          TextColumn("{task.fields[series]}"), TextColumn("{task.fields[rate]}"),
                          TimeRemainingColumn(), quiet=quiet)
    task = prog.add_task("study", total=None, series="", rate="")
    t0 = time.perf_counter()

    def update(units: int, units_total: int, series: int, series_total: int, trials: int) -> None:
        rate = trials / max(time.perf_counter() - t0, 1e-9)
        prog.update(task, completed=units, total=units_total, series=f"{series}/{series_total} series",
                    rate=f"{rate:.1f} trials/s")

    return prog, update


def _executor(scheduler: str | None):
    if scheduler is not None:
        check_scheduler(scheduler)
    client = dask_client(scheduler)
    return client, (client.get_executor() if client is not None else None)


def _study_of(study_file: Path | None, config: Path | None, set_: list[str] | None, stages: str | None,
              seeds: int | None, walk_files: str | None):
    """The study to run: the study file with the options' overrides, or the shorthand's study."""
    from typing import get_args

    from pydantic import ValidationError

    from bipedcli.runs.study_design import load_study, split_values, study_from_options
    from bipedcli.settings.config import parse_override

    if study_file is not None:
        s = load_study(study_file)
        if stages is not None or seeds is not None:
            raise BipedError("--stages and --seeds are for the shorthand; a study file sets stages and seeds itself")
        if config is not None:
            s.config = str(config)
        for item in set_ or []:
            key, _ = parse_override(item)
            vals = split_values(item.split("=", 1)[1])
            if len(vals) != 1:
                raise BipedError(f"--set {key}: a comma list makes a grid only without a study file; put it in "
                                 f"the file's design")
            s.base[key] = vals[0]
    else:
        if not set_ and stages is None and seeds is None:
            raise BipedError("give a STUDY.yaml, or --set KEY=a,b,c (and --stages, --seeds); see biped study -h")
        s = study_from_options(list(set_ or []), stages, seeds, config)
    if walk_files is not None:
        try:
            s.walk_files = walk_files  # validated by StudyFile (its Literal is the one list of choices)
        except ValidationError:
            choices = get_args(type(s).model_fields["walk_files"].annotation)
            raise BipedError(f"--walk-files must be {' or '.join(choices)}, not {walk_files!r}") from None
    return s


@app.command()
@user_errors
def study(
    study_file: Annotated[Optional[Path], typer.Argument(metavar="[STUDY.yaml]", help="Study file (base, stages, "
                                                         "design, seeds); without one, the --set/--stages/--seeds "
                                                         "shorthand.")] = None,
    config: ConfigOpt = None,
    set_: SetOpt = None,
    stages: Annotated[Optional[str], typer.Option(help="Shorthand: stages to run, e.g. walk,sweep.")] = None,
    seeds: Annotated[Optional[int], typer.Option(min=1, help="Seeds 1..N of the initial-posture perturbation for "
                                                 "every point (default: the config's seed).")] = None,
    walk_files: Annotated[Optional[str], typer.Option(help="What each walk keeps: all (timeseries, recording, "
                                                      "filmstrip) or summary (summary.json, steps; for hundreds of "
                                                      "walks). Default: the study file's, else all.")] = None,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    out: Annotated[Optional[Path], typer.Option(help="Output folder (also the resumable store); default "
                                                "results/studies/NAME.")] = None,
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Run the stages over many configurations: a grid, one key at a time, or random points, times seeds.

    With a STUDY file: its base, stages, design and seeds (--set KEY=VALUE adds a fixed
    override). Without one: `--set KEY=a,b,c` (a comma list) makes a grid axis, a
    single value a fixed override. Every point runs in its own folder under OUT,
    cached by fingerprint; all walks and push series share one pool (or one Dask
    cluster). Re-running resumes. Writes study.parquet, study.png, summary.json; a study
    that varies the terrain (configs/studies/terrain.yaml) also terrain_table.md and .json
    (what walks, the slope and step limits) and terrain.png.
    """
    from bipedcli.runs.study import StudyRunner

    say = Echo(as_json, quiet)
    s = _study_of(study_file, config, set_, stages, seeds, walk_files)
    out = out or Path("results/studies") / (s.name or "study")
    check_out_early(out, ["study.parquet", "study.png", "summary.json", "study.json"])
    n_workers = workers or os.cpu_count() or 1
    client, ex = _executor(scheduler)
    prog, update = _study_progress(quiet)
    try:
        runner = StudyRunner(s, out, executor=ex, workers=n_workers, progress=update,
                             label=f"dask {scheduler}" if client else f"{n_workers} worker process(es)", echo=say)
        say(f"study    {s.name}: {len(runner.points)} points ({s.design.kind if s.design else 'base only'}, "
            f"stages {', '.join(s.stages)}) into {out}")
        with prog:
            summary = runner.run()
    finally:
        if client is not None:
            client.close()
    c = summary["computed_now"]
    say(f"computed {c['walks_computed']} walks, {c['sweeps_computed']} sweeps ({c['series_computed']} series, "
        f"{c['trials_computed']} trials); reused {c['walks_reused']} walks, {c['sweeps_reused']} sweeps; "
        f"{summary['wall_time_s']:.1f} s wall")
    if summary.get("fell"):
        say(f"fell     in {summary['fell']} of {summary['points']} points' walks")
    if summary.get("sweep_failed"):
        say(f"no sweep for {summary['sweep_failed']} points (fell during the warm-up)")
    b = summary.get("best_point")
    if b:
        say(f"best D   {b['D']:.3f} at point {b['point']} {b['values']} seed {b['seed']}")
        if b.get("D_complete") is False:
            say.warn(f"that D is over {b.get('D_terms')} of 7 numbers only: not comparable with a complete D; "
                     "a study needs stages [walk, sweep] for all seven")
    for m in ("step_period_s", "omega_final_rad_s", "fwd_reset_max_n", "fwd_reset_min_n", "D"):
        st = summary["metrics"].get(m) or {}
        if st.get("n"):
            say(f"  {m:<22} {st['min']:.4g} .. {st['max']:.4g} (mean {st['mean']:.4g}, sd {st['std']:.3g}, "
                f"n {st['n']})")
    say(f"wrote    {out}/study.parquet, study.png, summary.json")
    for label, t in (summary.get("terrain") or {}).items():
        say(f"terrain  {label}: {t['limits']}")
    if summary.get("terrain"):
        say(f"wrote    {out}/terrain_table.md, terrain_table.json, terrain.png")
    say.result(summary)


@app.command()
@user_errors
def calibrate(
    calib_file: Annotated[Path, typer.Argument(metavar="CALIB.yaml", help="Calibration file (parameters with "
                                                "bounds, targets, optimiser settings).")],
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    out: Annotated[Optional[Path], typer.Option(help="Output folder (also the cache of evaluations); default "
                                                "results/calibrate/NAME.")] = None,
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Fit the assumptions the paper leaves open to a subset of its numbers; check on the held-out rest.

    scipy's differential evolution over the parameters' bounds; each evaluation is a
    walk and a coarse push sweep (cached: a rerun resumes), the final config is checked
    on the full sweep grid. Writes calibrated.yaml (a full config for `biped reproduce
    --config`), calibration.parquet, convergence.png, calibration.json.
    """
    from bipedcli.runs.calibrate import (
        CALIB_FILES,
        CALIB_KNOWN,
        check_bounds,
        load_calibration,
        run_calibration,
    )

    say = Echo(as_json, quiet)
    calib = load_calibration(calib_file)
    out = out or Path("results/calibrate") / (calib.name or "calibration")
    check_out_early(out, CALIB_FILES, CALIB_KNOWN)
    check_bounds(calib)
    n_workers = workers or os.cpu_count() or 1
    client, ex = _executor(scheduler)
    try:
        s = run_calibration(calib, out, executor=ex, workers=n_workers, echo=say)
    finally:
        if client is not None:
            client.close()
    for line in s.get("lines", []):
        say(line)
    say(f"wrote    {out}/calibrated.yaml, calibration.parquet, convergence.png, calibration.json")
    say.result({k: v for k, v in s.items() if k != "lines"})


@app.command()
@user_errors
def variants(
    seeds: Annotated[int, typer.Option(min=1, max=100, help="Walks from seeds 1..N per variant.")] = 10,
    quick: Annotated[bool, typer.Option("--quick", help="20 s walks and the sweep of reproduce --quick (a 0.5 rad "
                                        "grid searched to 0.25 N) instead of the config's 60 s walks and 0.1 rad "
                                        "grid.")] = False,
    only: Annotated[Optional[list[str]], typer.Option("--only", metavar="VARIANT", help="Only these variants "
                                                      "(repeatable): free, spring, locked.")] = None,
    robustness: Annotated[bool, typer.Option("--robustness/--no-robustness", help="Also walk each variant over "
                                             "the robustness set with its quick settings (seeds 1..2, 25 s walks: "
                                             "minutes; `biped robustness --config` runs the full set).")] = True,
    robustness_set: Annotated[Optional[Path], typer.Option("--robustness-set", metavar="SET.yaml", help="The "
                                                           "robustness set (default: the bundled "
                                                           "robustness.yaml); its quick settings are used.")] = None,
    workers: WorkersOpt = None,
    out: Annotated[Path, typer.Option(help="Output folder: one subfolder per variant. The default is where "
                                      "`biped report` (on results/reproduce) finds it.")] = Path(
                                          "results/reproduce/variants"),
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Which robot the paper had: each boom variant walks from seeds 1..N and takes the push sweep.

    free: the defaults (the boom keeps the sagittal plane, the torso's pitch is free, eq 17
    without offset). spring: configs/spring_boom.yaml (a pitch spring to the world and the
    reset offset alpha = 0.25 rad). locked: the defaults with a boom that holds the torso's
    pitch. `biped report` puts them side by side (section "Which robot the paper had") with
    each variant's robustness (fraction of the set's walks passed, the worst condition; the
    table in section "How robust is the gait"): the robustness set of `biped robustness`
    (configs/robustness.yaml) with its quick settings, seeds 1..2 and 25 s walks, into
    OUT/<variant>/robustness.
    """
    from bipedcli.runs.variants import run_variants

    say = Echo(as_json, quiet)
    t0 = time.perf_counter()
    res = run_variants(out, list(range(1, seeds + 1)), quick=quick, workers=workers or os.cpu_count() or 1,
                       echo=say, only=only, robustness=robustness,
                       robustness_set=robustness_set)
    say(f"done     in {time.perf_counter() - t0:.1f} s: {out}")
    say.result(res)
