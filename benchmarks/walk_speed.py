"""Closed-loop walk vs bare mj_step of the same model and trajectory, measured side by side in one run.

    python benchmarks/walk_speed.py [--seconds 10] [--rounds 3]

From one snapshot of the steady gait (10 s after standing):

* closed loop, C kernel: ``WalkSimulation.run`` (CPG + DMPs + heel-strike detection +
  fall check + a logged row every ``sim.log_every`` steps);
* closed loop, pure Python: the same with the readable loop (``BIPEDCLI_PURE_PYTHON``);
* bare physics: the closed loop's own actuator references, recorded step by step, replayed
  open loop from the same snapshot by MuJoCo's C rollout (``mujoco.rollout``), and by a
  plain Python loop of ``mujoco.mj_step``. Both reproduce the closed loop's trajectory
  (checked: same final state, bit for bit), so every side steps the same contacts.

Rounds are interleaved and the best round of each side is kept. ``ratio`` is the C
closed loop over the C rollout (the speed of the physics); the last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np
from mujoco import rollout

import bipedcli.sim.loop as simulation
from bipedcli.infra.paths import DEFAULT_DEMO
from bipedcli.inputs.demonstration import load_demonstration
from bipedcli.inputs.learn import learn
from bipedcli.settings.config import load_config
from bipedcli.sim.loop import WalkSimulation

FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


def _state(m, d, spec=FULL) -> np.ndarray:
    out = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, out, spec)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per round")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    cfg = load_config()
    weights = learn(cfg, load_demonstration(DEFAULT_DEMO, cfg.demo)).weights
    kernel = simulation.KERNEL
    sim = WalkSimulation(cfg, weights)
    sim.run(10.0)  # past the first step, into the steady gait
    snap = sim.snapshot()
    m, d = sim.m, sim.d
    n = int(round(args.seconds / sim.dt))

    # the closed loop's trajectory: its actuator references, one step at a time
    sim.restore(snap)
    controls = np.empty((n, m.nu))
    for i in range(n):
        sim.run(sim.dt)
        controls[i] = d.ctrl
    assert not sim.fell
    closed_final = _state(m, d)
    sim.restore(snap)
    state0, warm0 = _state(m, d), d.qacc_warmstart.copy()
    states, _ = rollout.rollout(m, d, state0, controls[None], initial_warmstart=warm0[None])
    same = bool(np.array_equal(states[0, -1], closed_final))

    def closed(pure: bool) -> float:
        sim.step_impl = "python" if pure else "c"
        sim.restore(snap)
        logged = sim.log_array().shape[0]  # the log of the rounds before
        t0 = time.perf_counter()
        sim.run(args.seconds, log_every=cfg.sim.log_every)
        rate = n / (time.perf_counter() - t0)
        assert not sim.fell and sim.log_array().shape[0] - logged == n // cfg.sim.log_every
        sim.step_impl = "c" if kernel is not None else "python"
        return rate

    def bare_rollout() -> float:
        sim.restore(snap)
        t0 = time.perf_counter()
        rollout.rollout(m, d, state0, controls[None], initial_warmstart=warm0[None])
        return n / (time.perf_counter() - t0)

    def bare_python() -> float:
        sim.restore(snap)
        step, ctrl = mujoco.mj_step, d.ctrl
        t0 = time.perf_counter()
        for u in controls:
            ctrl[:] = u
            step(m, d)
        rate = n / (time.perf_counter() - t0)
        assert np.array_equal(_state(m, d), closed_final)
        return rate

    sides = {"closed_c": lambda: closed(False), "closed_python": lambda: closed(True),
             "bare_rollout": bare_rollout, "bare_python_loop": bare_python}
    if kernel is None:
        del sides["closed_c"]
    best = dict.fromkeys(sides, 0.0)
    for _ in range(args.rounds):
        rates = {k: f() for k, f in sides.items()}
        best = {k: max(best[k], rates[k]) for k in sides}
        print("round: " + ", ".join(f"{k} {v:,.0f} steps/s" for k, v in rates.items()))
    phys = best["bare_rollout"]
    print(f"same trajectory (rollout's final state = the closed loop's, bit for bit): {same}")
    for k in ("closed_c", "closed_python"):
        if k in best:
            print(f"{k}: {best[k]:,.0f} steps/s = {best[k] / phys:.3f} of bare physics "
                  f"({1e6 / best[k] - 1e6 / phys:+.2f} us/step on {1e6 / phys:.2f} us/step)")
    print(f"bare python mj_step loop: {best['bare_python_loop'] / phys:.3f} of the C rollout")
    main_rate = best.get("closed_c", best["closed_python"])
    print(json.dumps({"closed_loop_steps_per_s": round(main_rate), "bare_steps_per_s": round(phys),
                      "ratio": round(main_rate / phys, 3),
                      "python_ratio": round(best["closed_python"] / phys, 3),
                      "bare_python_loop_steps_per_s": round(best["bare_python_loop"]),
                      "kernel": kernel is not None, "same_trajectory": same}))


if __name__ == "__main__":
    main()
