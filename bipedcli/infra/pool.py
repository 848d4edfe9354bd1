"""The process pool of every parallel command (sweep, study, calibration, analyses): spawned workers that
die with the command however it ends, and how a run on an executor is ended (cancelled, shut down or killed)."""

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


def _watch_parent(parent_pid: int) -> None:
    while True:
        time.sleep(PARENT_POLL_S)
        if os.getppid() != parent_pid:
            os._exit(1)


def _worker_init(parent_pid: int, death_signal: bool = True) -> None:
    """Pool initializer: the worker dies with the command however the command ends (SIGKILL included).
    ``death_signal``: PR_SET_PDEATHSIG (at once; but Linux sends it when the *thread* that started the worker
    ends, so a worker started from another thread than the main one relies on the parent watch alone)."""
    close_inherited_locks()  # a forked worker must not keep the output folder locked
    for s in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, signal.SIG_DFL)  # not the parent's "unwind" handler: a worker just ends
    if death_signal and sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:  # the parent died before the line above
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True, name="bipedcli-watch-parent").start()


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


def process_pool(workers: int):
    """The process pool of every parallel command (sweep, study, calibration, analyses): workers that die with
    the command. Workers are started fresh ("spawn"), not forked: a forked child inherits the parent's
    OpenGL/EGL state once the parent has rendered a filmstrip, and MuJoCo's renderer then hangs in it."""

    return _Pool(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                 initializer=_worker_init, initargs=(os.getpid(),))


class _Pool(ProcessPoolExecutor):
    """Workers start with Ctrl-C ignored: the command handles it (and kills them), so a worker that is still
    importing when it comes prints no traceback of its own. The disposition (from the main thread) or the
    blocked signal (from another thread, which cannot set dispositions) is inherited across exec."""

    def _spawn_process(self):
        main = threading.current_thread() is threading.main_thread()
        if main:
            old = signal.signal(signal.SIGINT, signal.SIG_IGN)
        else:
            mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        self._initargs = (self._initargs[0], main)  # see _worker_init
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
