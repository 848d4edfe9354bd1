"""The one driver loop (infra.jobs): jobs, their tasks, finish as soon as a job is done, errors, the session."""

from __future__ import annotations

import hashlib
from concurrent.futures import Executor, Future, ThreadPoolExecutor

import pytest

from bipedcli.infra.jobs import Inline, MapJob, Session, Task, cached, payload_key, run_jobs, run_map


def square(x):
    return x * x


def boom(x):
    raise ValueError(f"bad {x}")


class Chain:
    """start -> one task; each result -> the next, until n; records when finish ran."""

    def __init__(self, n, log, name):
        self.n, self.log, self.name, self.seen = n, log, name, []

    def start(self):
        return [Task(square, (1,), 1)]

    def on_result(self, task, value):
        self.seen.append(value)
        return [Task(square, (task.tag + 1,), task.tag + 1)] if task.tag < self.n else []

    def finish(self):
        self.log.append(self.name)
        return self.seen


def test_jobs_chain_their_tasks_and_finish_in_their_order():
    log = []
    with ThreadPoolExecutor(2) as ex:
        res = run_jobs([Chain(4, log, "a"), Chain(2, log, "b")], Session(ex))
    assert res == [[1, 4, 9, 16], [1, 4]]
    assert sorted(log) == ["a", "b"]


def test_a_job_without_tasks_finishes_at_once_and_in_flight_bounds_the_queue():
    submitted, arrived, most = [], [], [0]

    class Counting(Executor):
        def submit(self, fn, *a):
            submitted.append(a)
            most[0] = max(most[0], len(submitted) - len(arrived))
            f = Future()
            f.set_result(fn(*a))
            return f

    res = run_jobs([MapJob(square, []), MapJob(square, [(i,) for i in range(7)], each=lambda k, v: arrived.append(k))],
                   Session(Counting()), in_flight=2)
    assert res == [[], [i * i for i in range(7)]]
    assert most[0] == 2 and len(submitted) == 7


def test_an_error_of_a_task_is_raised_unless_the_job_catches_it():
    with pytest.raises(ValueError, match="bad 3"):
        run_map(boom, [(3,)], Session(Inline()))
    job = MapJob(boom, [(1,), (2,)], catch=(ValueError,))
    assert [str(e) for e in run_jobs([job], Session(Inline()))[0]] == ["bad 1", "bad 2"]


def test_a_failed_run_cancels_what_its_session_still_holds():
    held = []

    class Holding(Executor):  # runs the first task, holds the rest (a busy cluster)
        def submit(self, fn, *a):
            f = Future()
            held.append(f)
            if len(held) == 1:
                f.set_result(fn(*a))
            return f

    def stop(k, v):
        raise RuntimeError("stop")

    with pytest.raises(RuntimeError, match="stop"):
        with Session(Holding()) as s:
            run_map(square, [(i,) for i in range(5)], s, each=stop)
    assert held[0].done() and not held[0].cancelled()
    assert all(f.cancelled() for f in held[1:])


def test_the_worker_cache_builds_once_per_key_and_keeps_the_recent_ones():
    built = []

    def make(k):
        return lambda: built.append(k) or k

    keys = [payload_key("cfg", str(i)) for i in range(10)]
    assert payload_key("a", "b") == payload_key("a", "b") != payload_key("b", "a")
    assert payload_key("c", "w") == hashlib.sha256(b"c\nw").hexdigest()[:16]  # the sweep's key as before
    for k in keys[:3]:
        assert cached(k, make(k)) == k
    cached(keys[0], make(keys[0]))
    assert built == keys[:3]  # a hit builds nothing
    for k in keys[3:]:
        cached(k, make(k))
    cached(keys[0], make(keys[0]))  # the most recently used of the first three survived ...
    cached(keys[1], make(keys[1]))  # ... the least recently used one was dropped
    assert built.count(keys[0]) == 1 and built.count(keys[1]) == 2
