"""Push-sweep throughput on 1 worker and on all workers, side by side in one run.

    python benchmarks/sweep_speed.py [--phase-step 0.4]

Runs the same sub-grid of the default sweep (phase step --phase-step, both directions,
both conditions) into fresh stores with 1 worker and with one worker per core, and
prints trials per second of each (the trial phase only, without the warm-up walk)
and the parallel efficiency. The last line is a JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile

from bipedcli.config import load_config
from bipedcli.demonstration import load_demonstration
from bipedcli.learn import learn
from bipedcli.paths import DEFAULT_DEMO
from bipedcli.sweep import run_sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--phase-step", type=float, default=0.4)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    cfg = load_config(None, [f"sweep.phase_step_rad={args.phase_step}"])
    weights = learn(cfg, load_demonstration(DEFAULT_DEMO, cfg.demo)).weights
    rates = {}
    for n in (1, args.workers):
        with tempfile.TemporaryDirectory() as tmp:
            s, _ = run_sweep(cfg, weights, tmp, workers=n)
        rates[n] = s["trials_run"] / s["trial_wall_time_s"]
        print(f"{n} worker(s): {s['trials_run']} trials in {s['trial_wall_time_s']:.1f} s = {rates[n]:.1f} trials/s")
    eff = rates[args.workers] / (args.workers * rates[1])
    print(f"parallel efficiency on {args.workers} workers: {100 * eff:.0f}%")
    print(json.dumps({"trials_per_s_1": round(rates[1], 2), f"trials_per_s_{args.workers}": round(rates[args.workers], 2),
                      "workers": args.workers, "parallel_efficiency": round(eff, 3)}))


if __name__ == "__main__":
    main()
