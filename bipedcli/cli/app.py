"""The ``biped`` command line: learn -> walk -> perturb sweep -> report.

Every command takes ``--config FILE`` (YAML; default ``configs/default.yaml``) and
repeatable ``--set section.key=value`` overrides, writes the resolved config and
provenance into its output folder, and turns bad input into one line on stderr
and exit code 2.
"""

import sys
import warnings

from bipedcli.infra.threads import single_threaded_blas

single_threaded_blas()  # before anything imports numpy (infra/threads.py says why)

import typer  # noqa: E402
from typer.exceptions import TyperException  # noqa: E402

# the order in which the modules register their commands is the order of `biped -h`
# isort: off
from bipedcli.cli import commands  # noqa: F401, E402
from bipedcli.cli import stumble  # noqa: F401, E402
from bipedcli.cli import study  # noqa: F401, E402
from bipedcli.cli import robustness  # noqa: F401, E402
from bipedcli.cli import analyze  # noqa: F401, E402
from bipedcli.cli import view  # noqa: F401, E402
# isort: on
from bipedcli.cli.common import app, fail_line  # noqa: E402


_SHOWN: set[str] = set()


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A Python warning (a library's: MuJoCo's compiler deprecating an attribute of the user's model, say) as one
    line on stderr, ``warning  ...`` like the command's own, each message once (not the source line it came from)."""
    text = " ".join(str(message).split())
    if text in _SHOWN:
        return
    _SHOWN.add(text)
    print(f"warning  {text}", file=sys.stderr if file is None else file)


def _in_a_starting_worker() -> bool:
    """A pool worker (spawned, or forked by the fork server) that is importing the user's script as its __main__:
    a script that calls main() unguarded would run the command again there, and wait for its own parent's lock."""
    import multiprocessing

    return bool(getattr(multiprocessing.current_process(), "_inheriting", False))  # set while a child prepares


def main(argv: list[str] | None = None) -> int:
    """The ``biped`` command: a usage error (unknown option, bad value, unknown command) is one line on
    stderr and exit code 2, like every other bad input; ``biped`` or a group alone prints its help."""
    if _in_a_starting_worker():
        fail_line("biped's main() was called while a worker process started: each worker imports the script that "
                  "calls it again; put the call under if __name__ == \"__main__\":")
        return 2
    shown_before, warnings.showwarning = warnings.showwarning, _one_line_warning
    _SHOWN.clear()
    try:
        return _run(argv)
    finally:
        warnings.showwarning = shown_before  # (main called from Python: its own warnings as they were)


def _run(argv: list[str] | None) -> int:
    try:
        code = app(argv, standalone_mode=False, prog_name="biped")
    except typer.Abort:  # Ctrl-C outside a command's own handling (while parsing, say)
        fail_line("interrupted")
        return 130
    except TyperException as exc:
        if type(exc).__name__ == "NoArgsIsHelpError":  # `biped` alone: the help, as typer shows it
            exc.show()
            return 2
        ctx = getattr(exc, "ctx", None)
        where = f" (see {ctx.command_path} -h)" if ctx is not None else " (see biped -h)"
        fail_line(exc.format_message() + where)
        return getattr(exc, "exit_code", 2) or 2
    return code if isinstance(code, int) else 0


#: exit codes of a command ended by a signal (SIGHUP 129, Ctrl-C 130, SIGTERM 143): its error line is printed after
#: its outputs are whole and its workers stopped; what is left is the interpreter's own shutdown (atexit joins of
#: threads), which once hung past 30 s after a Ctrl-C in CI (a fresh clone's .ci/run; not reproduced in 14 tries):
#: the console command then ends at most EXIT_GRACE_S later, with the same code
SIGNAL_EXIT_CODES, EXIT_GRACE_S = (129, 130, 143), 5.0


def console() -> int:
    """The console script ``biped`` (and ``python -m bipedcli``): ``main``, and after a signal's exit a bounded
    shutdown. Not for a Python caller of ``main``: the guard ends the whole process."""
    code = main()
    if code in SIGNAL_EXIT_CODES:
        bounded_exit(code)
    return code


def bounded_exit(code: int, grace_s: float = EXIT_GRACE_S) -> None:
    """End this process with ``code`` ``grace_s`` from now if it has not ended by itself (a daemon thread)."""
    import os
    import threading
    import time

    def guard() -> None:
        time.sleep(grace_s)
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)

    threading.Thread(target=guard, daemon=True, name="bipedcli-exit-guard").start()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(console())
