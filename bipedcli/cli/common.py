"""What every biped command shares: the typer app, the common options, one-line errors, progress bars,
the Dask connection."""

from __future__ import annotations

import functools
import re
import time
from pathlib import Path
from typing import Annotated, Literal, Optional

import typer

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import shown
from bipedcli.settings.config import clip

CONTEXT = {"help_option_names": ["-h", "--help"]}

app = typer.Typer(
    add_completion=True,
    no_args_is_help=True,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    context_settings=CONTEXT,
    help="Learn biped walking from a human demonstration with rhythmic DMPs and test it in MuJoCo "
         "(Nakanishi et al. 2004). Start with `biped learn`.",
)

ConfigOpt = Annotated[Optional[Path], typer.Option("--config", "-c", help="YAML config (default: the bundled "
                                                   "configs/default.yaml).")]
SetOpt = Annotated[Optional[list[str]], typer.Option("--set", "-s", metavar="KEY=VALUE",
                                                     help="Override one config key, e.g. --set dmp.n_kernels=40 (repeatable; "
                                                          "the value is read as YAML).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print the summary as one JSON object on stdout "
                                       "(messages go to stderr).")]
FigureFormatOpt = Annotated[Literal["png", "svg", "pdf"], typer.Option(
    "--figure-format", help="The report's figures as png, svg or pdf files (svg: embedded as such; pdf: the page "
    "embeds PNG copies). Figures copied from a stage's folder stay PNG.")]
QuietOpt = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bars and no summary lines "
                                        "(errors still go to stderr).")]


class Echo:
    """Where a command's human-readable lines go: stdout, stderr (with --json) or nowhere (-q)."""

    def __init__(self, as_json: bool = False, quiet: bool = False):
        self.as_json, self.quiet = as_json, quiet

    def __call__(self, line: str) -> None:
        if not self.quiet:
            typer.echo(shown(line), err=self.as_json)  # a file name that is not UTF-8: its bytes as \xNN

    def warn(self, line: str) -> None:
        """A result that is probably wrong, and what to do: on stderr, also with --json and -q."""
        typer.echo(shown(f"warning  {line}"), err=True)

    def result(self, summary: dict) -> None:
        """The summary as one JSON object on stdout (with --json)."""
        if self.as_json:
            from bipedcli.infra.outputs import to_json

            typer.echo(to_json(summary).strip())


def _version(value: bool) -> None:
    if value:
        from bipedcli import __version__

        typer.echo(f"bipedcli {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                                help="Print the version and exit.")] = False) -> None:
    """Learn biped walking from a human demonstration and test it in MuJoCo."""


def fail_line(msg: str) -> None:
    """The one line on stderr of every refusal: ``error: MESSAGE`` (clipped, on one line)."""
    typer.echo(f"error: {clip(msg)}", err=True)


def fail(msg: str, code: int = 2) -> None:
    fail_line(msg)
    raise typer.Exit(code)


def user_errors(fn):
    """Turn BipedError (and the machine's own faults: disk full, no memory) into one line and exit
    code 2; Ctrl-C into exit 130; SIGTERM/SIGHUP unwind like Ctrl-C (outputs stay whole, workers stop)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from bipedcli.infra.outputs import Terminated, terminate_on_signals

        try:
            with terminate_on_signals():
                return fn(*args, **kwargs)
        except BipedError as exc:
            fail(str(exc))
        except Terminated as exc:
            fail(str(exc), exc.code)
        except KeyboardInterrupt:
            fail("interrupted", 130)
        except MemoryError:
            fail("out of memory (a config value asks for too much work?)")
        except OSError as exc:
            where = f"{exc.filename}: " if exc.filename else ""
            fail(f"{where}{exc.strerror or exc}")
        except Exception as exc:  # noqa: BLE001  (MuJoCo's FatalError, not imported here: --help stays light)
            if type(exc).__name__ != "FatalError" or not type(exc).__module__.startswith("mujoco"):
                raise
            fail(f"MuJoCo: {str(exc).strip().splitlines()[0] if str(exc).strip() else 'fatal error'} (the model "
                 f"asks for more than MuJoCo's memory: fewer bodies and geoms, or a larger <size memory=...>)")

    return wrapper


def check_out_early(out: Path, expect, allowed=None) -> None:
    """Refuse an unusable --out before any computation (``allowed``: what the folder may hold besides)."""
    from bipedcli.infra.outputs import check_out

    check_out(out, expect=expect, allowed=allowed)


def rich_progress(*columns, quiet: bool = False):
    """A transient rich progress bar on stderr, shown only on a terminal and without -q."""
    from rich.console import Console
    from rich.progress import Progress

    console = Console(stderr=True)
    return Progress(*columns, console=console, transient=True, disable=quiet or not console.is_terminal)


def sim_progress(total: float, label: str, quiet: bool = False):
    """A rich progress bar over simulated seconds; returns (context manager, callback)."""
    from rich.progress import BarColumn, TextColumn, TimeRemainingColumn

    prog = rich_progress(TextColumn(label), BarColumn(), TextColumn("{task.completed:.1f}/{task.total:.0f} s sim"),
                          TimeRemainingColumn(), quiet=quiet)
    task = prog.add_task(label, total=total)
    return prog, lambda t: prog.update(task, completed=min(t, total))


def sweep_progress(quiet: bool = False):
    """Series done, trials per second and time left."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeRemainingColumn,
    )

    prog = rich_progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TextColumn("series"),
                          TextColumn("{task.fields[rate]}"), TimeRemainingColumn(), quiet=quiet)
    task = prog.add_task("sweep", total=None, rate="")
    t0 = time.perf_counter()

    def update(done: int, total: int, trials: int) -> None:
        rate = trials / max(time.perf_counter() - t0, 1e-9)
        prog.update(task, completed=done, total=total, rate=f"{rate:.1f} trials/s")

    return prog, update


SCHEDULER = re.compile(r"^(tcp|tls)://(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+):([0-9]{1,5})$")
CONNECT_TIMEOUT_S = 15.0
WORKERS_TIMEOUT_S = 30.0


def check_scheduler(address: str) -> str:
    """``tcp://host:port`` or ``tls://host:port``, else a one-line error."""
    m = SCHEDULER.match(address.strip())
    if not m or not 0 < int(m.group(3)) < 65536:
        raise BipedError(f"--scheduler expects a Dask scheduler address like tcp://HOST:8786 or tls://HOST:8786, "
                         f"got {address[:80]!r}")
    return address.strip()


def run_sweep_like(scheduler: str | None, quiet: bool, run):
    """A sweep-like stage on --scheduler's Dask cluster (or the stage's own process pool) with the sweep's
    progress bar: ``run(executor, progress, label)``'s value; the client is closed whatever happens."""
    client = dask_client(scheduler)
    prog, update = sweep_progress(quiet)
    try:
        with prog:
            return run(client.get_executor() if client else None, update, f"dask {scheduler}" if client else None)
    finally:
        if client is not None:
            client.close()


def dask_client(scheduler: str | None):
    """A Dask client for --scheduler (with at least one worker), else None (the sweep makes its own process pool).

    Connecting runs in a daemon thread with a hard time limit: a port where something else
    answers (an HTTP server, say) can keep Dask's handshake waiting far longer than its own timeout.
    """
    if scheduler is None:
        return None
    address = check_scheduler(scheduler)
    connect_timeout, workers_timeout = CONNECT_TIMEOUT_S, WORKERS_TIMEOUT_S
    try:
        from distributed import Client
    except ImportError:
        raise BipedError("--scheduler needs dask: pip install \"bipedcli[dask]\"") from None
    import threading

    box: dict = {}

    def connect() -> None:
        try:
            box["client"] = Client(address, timeout=f"{connect_timeout:g}s")
        except BaseException as exc:  # noqa: BLE001  (reported below)
            box["error"] = exc

    th = threading.Thread(target=connect, daemon=True, name="dask-connect")
    th.start()
    th.join(connect_timeout + 5.0)
    if "client" not in box:
        exc = box.get("error")
        why = f": {clip(str(exc) or type(exc).__name__, 120)}" if exc is not None else f" within {connect_timeout:g} s"
        raise BipedError(f"cannot reach a Dask scheduler at {address}{why}")
    client = box["client"]
    try:
        client.wait_for_workers(1, timeout=workers_timeout)
    except (TimeoutError, OSError):
        client.close()
        raise BipedError(f"the Dask scheduler at {address} has no workers (waited {workers_timeout:g} s); "
                         f"start one with `dask worker {address}`") from None
    return client
