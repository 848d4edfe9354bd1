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

from .config import config_to_yaml, load_config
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
    from .demonstration import load_demonstration
    from .learn import learn as run_learn
    from .outputs import to_json, write_all
    from .paths import DEFAULT_DEMO
    from .plots import learn_figure

    overrides = list(set_ or [])
    if demo is not None:
        overrides.append(f"demo.path={demo}")
    cfg = load_config(config, overrides)
    path = Path(cfg.demo.path) if cfg.demo.path else DEFAULT_DEMO
    t0 = time.perf_counter()
    result = run_learn(cfg, load_demonstration(path, cfg.demo))
    summary = dict(result.summary)
    summary["wall_time_s"] = time.perf_counter() - t0
    summary["provenance"] = {k: v for k, v in result.weights.provenance.items() if k != "config"}
    files = {
        "weights.json": result.weights.model_dump_json(indent=1) + "\n",
        "summary.json": to_json(summary),
        "config.yaml": config_to_yaml(cfg),
        "learn.png": learn_figure(result),
    }
    write_all(out, files)
    s = result.summary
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
