"""Jobs on an executor: the one driver loop of every parallel command (sweep, study, calibration, the
stability forks), the executor a run holds (a pool of its own or a given one, released in one place),
and the worker-side cache of what a payload builds.

A job is three methods: ``start() -> tasks``, ``on_result(task, value) -> more tasks`` and
``finish() -> result``; :func:`run_jobs` feeds the tasks of any number of jobs to one
``concurrent.futures.Executor`` (a process pool from ``infra.pool``, a Dask client's, or
:class:`Inline`, this thread) and calls a job's ``finish`` as soon as none of its tasks is queued
or running. A task's value is ``future.result()``; a job that expects an error of its task sets
``catch`` (the exception types) and gets the exception as the value.
"""

from __future__ import annotations

import hashlib
import threading
from collections import deque
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

from bipedcli.infra.pool import process_pool, release


@dataclass(frozen=True)
class Task:
    """A picklable call ``fn(*args)`` for a worker; ``tag`` tells the job what came back."""

    fn: Callable
    args: tuple = ()
    tag: Any = None


class Job(Protocol):
    catch: tuple  # exception types of a task handed to on_result as its value (empty: raised)

    def start(self) -> list[Task]: ...

    def on_result(self, task: Task, value) -> list[Task]: ...

    def finish(self): ...


class Inline(Executor):
    """An executor that runs each task at once, in this thread (one worker, or inside a worker)."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001  (re-raised by result())
            fut.set_exception(exc)
        return fut


class Session:
    """The executor of one run: ``executor`` if given, else a process pool of ``workers`` (or
    :class:`Inline` with ``inline`` and one worker). Every future submitted through it is tracked;
    :meth:`close` (the one place a run's executor is released) cancels what is still pending and
    shuts an own pool down after success, or kills its workers otherwise."""

    def __init__(self, executor: Executor | None = None, workers: int = 1, inline: bool = False):
        self.own = executor is None
        if executor is not None:
            self.executor = executor
        else:  # a pool starts its workers on the first submit: one that gets no task costs nothing
            self.executor = Inline() if inline and workers <= 1 else process_pool(workers)
        self.futures: list[Future] = []

    def submit(self, fn, *args) -> Future:
        fut = self.executor.submit(fn, *args)
        if not fut.done():
            if len(self.futures) > 1000:
                self.futures = [f for f in self.futures if not f.done()]
            self.futures.append(fut)
        return fut

    def close(self, ok: bool) -> None:
        """Cancel what is pending; an own pool: shut down (``ok``) or its workers killed."""
        futures, self.futures = self.futures, []
        if not isinstance(self.executor, Inline):
            release(self.executor, futures, self.own, ok)

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(exc_type is None)


def run_jobs(jobs: list, session: Session, in_flight: int | None = None) -> list:
    """Run ``jobs`` on ``session``'s executor (at most ``in_flight`` tasks queued at once, None: all that
    are ready); returns each job's ``finish()``, in the order of ``jobs``."""
    backlog: deque = deque()
    pending: dict[Future, tuple[int, Task]] = {}
    open_tasks = [0] * len(jobs)
    results: list = [None] * len(jobs)

    def add(i: int, tasks: list[Task]) -> None:
        backlog.extend((i, t) for t in tasks)
        open_tasks[i] += len(tasks)
        if open_tasks[i] == 0:
            results[i] = jobs[i].finish()

    def submit_ready() -> None:
        while backlog and (in_flight is None or len(pending) < in_flight):
            i, t = backlog.popleft()
            pending[session.submit(t.fn, *t.args)] = (i, t)

    for i, job in enumerate(jobs):
        add(i, job.start())
    submit_ready()
    while pending:  # the one submit/wait loop of the package
        done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
        for fut in done:
            i, t = pending.pop(fut)
            open_tasks[i] -= 1
            try:
                value = fut.result()
            except getattr(jobs[i], "catch", ()) as exc:
                value = exc
            add(i, jobs[i].on_result(t, value))
            submit_ready()
    return results


@dataclass
class MapJob:
    """``fn(*args)`` for each args in ``calls``; ``each(k, value)`` as each arrives; finish: the values in order."""

    fn: Callable
    calls: list
    each: Callable | None = None
    catch: tuple = ()
    values: list = field(default_factory=list)

    def start(self) -> list[Task]:
        self.values = [None] * len(self.calls)
        return [Task(self.fn, tuple(a), k) for k, a in enumerate(self.calls)]

    def on_result(self, task: Task, value) -> list[Task]:
        self.values[task.tag] = value
        if self.each is not None:
            self.each(task.tag, value)
        return []

    def finish(self) -> list:
        return self.values


def run_map(fn: Callable, calls: list, session: Session, each: Callable | None = None, catch: tuple = ()) -> list:
    """:class:`MapJob` through :func:`run_jobs`: ``[fn(*a) for a in calls]`` on the session's executor (an
    exception of ``catch`` types in the list in place of its value)."""
    return run_jobs([MapJob(fn, list(calls), each, catch)], session)[0]


def apply(fn: Callable, *args):
    """A task of any function: ``run_map(apply, [(fn, *args), (gn, *args2)], ...)`` maps different calls at once."""
    return fn(*args)


# --------------------------------------------------------------------------- the worker's cache
WORKER_CACHE = 8  # objects kept per worker thread (one per payload: config, weights, options)
_LOCAL = threading.local()  # per thread: a Dask worker with several threads runs tasks at once


def payload_key(*parts: str) -> str:
    """The cache key of a payload (its JSON parts)."""
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16]


def cached(key: str, build: Callable[[], Any]):
    """The object built for ``key`` in this worker thread (``build()`` on a miss; the least recently used
    of ``WORKER_CACHE`` dropped)."""
    cache = getattr(_LOCAL, "objects", None)
    if cache is None:
        cache = _LOCAL.objects = {}
    if key not in cache:
        while len(cache) >= WORKER_CACHE:  # a study interleaves its points' series: keep a few models built
            cache.pop(next(iter(cache)))
        cache[key] = build()
    obj = cache.pop(key)
    cache[key] = obj  # most recently used last
    return obj
