"""The process pool of every parallel command (sweep, study, calibration, analyses): fresh workers (a fork
server's, else spawned) that die with the command however it ends, and how a run on an executor is ended
(cancelled, shut down or killed)."""

from __future__ import annotations

import ctypes
import importlib
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor

from bipedcli.infra.outputs import close_inherited_locks

PARENT_POLL_S = 0.5  # a worker whose parent is gone exits within this (PR_SET_PDEATHSIG: at once, on Linux)
#: what the fork server imports once, before it forks any worker: the libraries every worker task needs (about
#: 1.3 s of CPU a worker when each imported them itself); a name that does not import is skipped. Not bipedcli
#: itself: Python 3.11's fork server imports these with the working directory first on its path (it ignores the
#: command's sys.path), so from a checkout's root it found the source tree's bipedcli/ (which has no configs/
#: there) instead of the installed package, and every worker inherited that half-imported package and died
#: (the README's quick start, a plain `pip install .` run in the clone); each worker imports bipedcli (about
#: 0.25 s) with the command's path
PRELOAD = ("numpy", "scipy.signal", "pandas", "pyarrow.parquet", "mujoco", "matplotlib.pyplot", "pydantic", "yaml")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    return True


def _orphaned(parent: int, command_pid: int) -> bool:
    """The worker's parent (the command, or the fork server the command started) or the command is gone."""
    return os.getppid() != parent or (parent != command_pid and not _alive(command_pid))


def _watch_parent(parent: int, command_pid: int) -> None:
    while True:
        time.sleep(PARENT_POLL_S)
        if _orphaned(parent, command_pid):
            os._exit(1)


def _worker_init(command_pid: int, death_signal: bool = True) -> None:
    """Pool initializer: the worker dies with the command however the command ends (SIGKILL included).
    A fork server's worker is its child, not the command's: the server ends when the command does (its pipe
    to the command closes), and the worker dies with the server and watches the command too.
    ``death_signal``: PR_SET_PDEATHSIG (at once; but Linux sends it when the *thread* that started the worker
    ends, so a worker spawned from another thread than the main one relies on the parent watch alone)."""
    close_inherited_locks()  # a forked worker must not keep the output folder locked
    for s in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, signal.SIG_DFL)  # not the parent's "unwind" handler: a worker just ends
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the command's: it kills its workers
    if death_signal and sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    parent = os.getppid()
    if parent == 1 or _orphaned(parent, command_pid):  # the parent died before the line above
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent, command_pid), daemon=True,
                     name="bipedcli-watch-parent").start()


def kill_pool(ex, processes) -> None:
    """Stop a process pool now: queued work cancelled, running workers killed (not left to finish)."""
    for p in processes:
        try:
            p.kill()
        except (OSError, ValueError, AttributeError):
            pass
    ex.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        try:
            p.join(2.0)
        except (OSError, ValueError, AttributeError, AssertionError):
            pass


def warm_up(modules: tuple[str, ...]) -> None:
    """A pool task that only imports ``modules``: submitted first, the workers import while the command does."""
    for name in modules:
        importlib.import_module(name)


def started_pool(workers: int, modules: tuple[str, ...]):
    """:func:`process_pool` with every worker started now (from this thread) and importing ``modules``."""
    pool = process_pool(workers)
    for _ in range(workers):
        pool.submit(warm_up, modules)
    return pool


def start_method() -> str:
    """"forkserver" where the platform has it, else "spawn". Never a plain fork of the command: a forked child
    inherits the parent's OpenGL/EGL state once the parent has rendered a filmstrip, and MuJoCo's renderer then
    hangs in it. The fork server is a fresh process (started like a spawned worker, it never renders) that
    imports PRELOAD once and forks each worker from itself: a worker starts in milliseconds instead of
    importing numpy, pandas and MuJoCo anew."""
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def process_pool(workers: int, method: str | None = None):
    """The process pool of every parallel command (sweep, study, calibration, analyses): workers that die with
    the command, started by ``method`` ("forkserver" or "spawn"; default :func:`start_method`)."""
    method = method or start_method()
    if method not in ("forkserver", "spawn"):
        raise ValueError(f"a pool's workers start by forkserver or spawn, not {method!r}")
    ctx = multiprocessing.get_context(method)
    if method == "forkserver":
        ctx.set_forkserver_preload(list(PRELOAD))  # read when the server starts (once per command)
    return _Pool(max_workers=workers, mp_context=ctx, initializer=_worker_init, initargs=(os.getpid(),))


class _Pool(ProcessPoolExecutor):
    """Workers start with Ctrl-C ignored: the command handles it (and kills them), so a worker (or the fork
    server) that is still importing when it comes prints no traceback of its own. The disposition (from the
    main thread) or the blocked signal (from another thread, which cannot set dispositions) is inherited across
    exec; ``_worker_init`` then ignores it in every worker."""

    def _spawn_process(self):
        main = threading.current_thread() is threading.main_thread()
        if main:
            old = signal.signal(signal.SIGINT, signal.SIG_IGN)
        else:
            mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        # see _worker_init: a fork server's workers are forked by its main thread
        self._initargs = (self._initargs[0], main or self._mp_context.get_start_method() == "forkserver")
        try:
            super()._spawn_process()
        finally:
            if main:
                signal.signal(signal.SIGINT, old)
            else:
                signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def release(ex, futures, own: bool, finished: bool) -> None:
    """End a run on an executor: cancel what is still pending (a Dask cluster drops what this command no
    longer waits for) and, for a pool of our own, shut it down after success or kill its workers otherwise."""
    for f in futures:
        f.cancel()
    if own:
        if finished:
            ex.shutdown(wait=True)
        else:
            stop_pool(ex)


def stop_pool(ex) -> None:
    """Kill a pool made by :func:`process_pool` now (queued work cancelled, running workers killed)."""
    kill_pool(ex, list((getattr(ex, "_processes", None) or {}).values()))
