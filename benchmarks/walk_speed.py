"""Closed-loop walk vs bare mj_step of the same model, measured side by side in one run.

    python benchmarks/walk_speed.py [--seconds 20]

Closed loop: `WalkSimulation.run` (CPG + DMPs + heel-strike detection + logging every
sim.log_every steps) from a steady gait. Bare: a plain `mujoco.mj_step` loop from the
same snapshot with the actuator references frozen (the robot is then physics only).
The two are interleaved in rounds and the best round of each is kept. The last line
is a JSON object with closed_loop_steps_per_s, bare_steps_per_s and ratio.
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco

from bipedcli.config import load_config
from bipedcli.demonstration import load_demonstration
from bipedcli.learn import learn
from bipedcli.paths import DEFAULT_DEMO
from bipedcli.simulation import WalkSimulation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per round")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    cfg = load_config()
    weights = learn(cfg, load_demonstration(DEFAULT_DEMO, cfg.demo)).weights
    sim = WalkSimulation(cfg, weights)
    sim.run(10.0)  # past the first step, into the steady gait
    snap = sim.snapshot()
    n = int(round(args.seconds / sim.dt))
    m, d = sim.m, sim.d
    best_closed = best_bare = 0.0
    for _ in range(args.rounds):
        sim.restore(snap)
        sim.rows.clear()
        t0 = time.perf_counter()
        sim.run(args.seconds, log_every=cfg.sim.log_every)
        closed = n / (time.perf_counter() - t0)
        assert not sim.fell
        sim.restore(snap)
        step = mujoco.mj_step
        t0 = time.perf_counter()
        for _ in range(n):
            step(m, d)
        bare = n / (time.perf_counter() - t0)
        best_closed, best_bare = max(best_closed, closed), max(best_bare, bare)
        print(f"round: closed loop {closed:,.0f} steps/s, bare mj_step {bare:,.0f} steps/s")
    print(f"controller + logging: {1e6 / best_closed - 1e6 / best_bare:.1f} us/step on top of "
          f"{1e6 / best_bare:.1f} us/step of physics")
    print(json.dumps({"closed_loop_steps_per_s": round(best_closed), "bare_steps_per_s": round(best_bare),
                      "ratio": round(best_closed / best_bare, 3)}))


if __name__ == "__main__":
    main()
