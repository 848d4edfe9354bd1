"""Pool start-up: how long until every worker of a new pool has run a task that imports what the sweep's
workers import, for workers forked by the fork server (the default, ``infra.pool.start_method``) and for
spawned ones, side by side in one run. Three pools one after the other in one process (a command that starts
one pool pays the first; the test suite and ``biped reproduce`` start many).

    python benchmarks/pool_start.py [--workers N] [--pools K]

The last line is a JSON object.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import textwrap

SIDE = textwrap.dedent("""
    import json, sys, time
    from bipedcli.infra.pool import process_pool, stop_pool, warm_up
    from bipedcli.runs.plan import WORKER_MODULES
    method, workers, pools = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    out = []
    for _ in range(pools):
        t0 = time.perf_counter()
        ex = process_pool(workers, method=method)
        for f in [ex.submit(warm_up, WORKER_MODULES) for _ in range(workers)]:
            f.result()
        out.append(time.perf_counter() - t0)
        stop_pool(ex)
    print(json.dumps(out))
""")


def side(method: str, workers: int, pools: int) -> list[float]:
    # each side in a fresh interpreter: neither inherits the other's fork server or imports
    res = subprocess.run([sys.executable, "-c", SIDE, method, str(workers), str(pools)], capture_output=True,
                         text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--pools", type=int, default=3)
    a = ap.parse_args()
    spawn, fork = side("spawn", a.workers, a.pools), side("forkserver", a.workers, a.pools)
    print(f"{'pool':>5} {'spawn (s)':>10} {'forkserver (s)':>15} {'ratio':>7}")
    for i, (s, f) in enumerate(zip(spawn, fork), 1):
        print(f"{i:>5} {s:>10.3f} {f:>15.3f} {s / f:>7.1f}")
    print(json.dumps({"workers": a.workers, "spawn_s": spawn, "forkserver_s": fork}))


if __name__ == "__main__":
    main()
