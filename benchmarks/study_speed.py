"""Study parallel efficiency, and the sweep's trials per series before/after the neighbour bracket, in one run.

    python benchmarks/study_speed.py [--workers 2] [--phase-step 0.5] [--full-sweep]

1. The same study (a 2 x 2 grid, walk + sweep at --phase-step) into fresh folders with 1 worker
   and with --workers, on one process pool each; the execution wall time (learning excluded)
   of each and the parallel efficiency T1 / (N * TN).
2. With --full-sweep: the default sweep (0.1 rad grid, both directions and conditions) with
   sweep.bracket = scan (before) and = neighbour (after), on --workers: trials per series, trials
   in all, trial wall time, and how many series agree within the resolution (of those that are
   monotonic judged by the forces both searches tried). The last line is a JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path


def study_time(workers: int, phase_step: float) -> float:
    from bipedcli.runs.study import StudyRunner
    from bipedcli.runs.study_design import study_from_options

    sets = ["robot.boom_pitch_stiffness=9,11", "cpg.adaptation_gain=0.5,0.8", f"sweep.phase_step_rad={phase_step}",
            "sim.duration_s=20", "sweep.warmup_s=20"]
    s = study_from_options(sets, "walk,sweep", None, None)
    with tempfile.TemporaryDirectory() as tmp:
        r = StudyRunner(s, Path(tmp) / "s", workers=workers)
        r.run()
        return r.exec_wall_s


def full_sweep(workers: int) -> dict:
    from bipedcli.experiments.sweep import Store, run_sweep
    from bipedcli.runs.stages import weights_and_inputs
    from bipedcli.settings.config import load_config

    out = {}
    stores = {}
    for br in ("scan", "neighbour"):
        cfg = load_config(None, [f"sweep.bracket={br}"])
        w, _ = weights_and_inputs(None, cfg)
        tmp = tempfile.mkdtemp()
        t0 = time.perf_counter()
        s, _ = run_sweep(cfg, w, Path(tmp) / "s", workers=workers)
        st = Store(Path(tmp) / "s")
        st.fp = s["fingerprint"]
        stores[br] = st.done()
        out[br] = {"trials": s["trials_total"], "trials_per_series": round(s["trials_per_series"], 2),
                   "trial_wall_s": round(s["trial_wall_time_s"], 1), "wall_s": round(time.perf_counter() - t0, 1),
                   "D": round(s["score"]["D"], 3)}
        print(f"sweep bracket={br:<9} {s['trials_total']} trials, {s['trials_per_series']:.2f} per series, "
              f"trials {s['trial_wall_time_s']:.1f} s wall, D {s['score']['D']:.3f}")
    agree, differ, non_mono = 0, [], 0
    for k, a in stores["scan"].items():
        b = stores["neighbour"][k]
        tried = {}
        for f, ok in a["tried"] + b["tried"]:
            tried[abs(f)] = ok
        fs = sorted(tried)
        first_fail = next((f for f in fs if not tried[f]), None)
        if first_fail is not None and any(tried[f] for f in fs if f > first_fail):
            non_mono += 1
        elif abs(a["max_force_n"] - b["max_force_n"]) <= 0.1 + 1e-9:
            agree += 1
        else:
            differ.append(k)
    out["agreement"] = {"monotonic_series": agree + len(differ), "agree_within_0.1_n": agree, "differ": differ,
                        "non_monotonic_series": non_mono, "series": len(stores["scan"])}
    print(f"agreement: {agree} of {agree + len(differ)} monotonic series within 0.1 N; {non_mono} of "
          f"{len(stores['scan'])} series non-monotonic (survival windows: the two searches may find different edges)")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--phase-step", type=float, default=0.5)
    ap.add_argument("--full-sweep", action="store_true")
    args = ap.parse_args()
    t1 = study_time(1, args.phase_step)
    print(f"study on 1 worker: {t1:.1f} s")
    tn = study_time(args.workers, args.phase_step)
    print(f"study on {args.workers} workers: {tn:.1f} s")
    eff = t1 / (args.workers * tn)
    print(f"study parallel efficiency on {args.workers} workers: {100 * eff:.0f}%")
    res = {"study_s_1": round(t1, 1), f"study_s_{args.workers}": round(tn, 1), "workers": args.workers,
           "parallel_efficiency": round(eff, 3)}
    if args.full_sweep:
        res["full_sweep"] = full_sweep(args.workers)
    print(json.dumps(res))


if __name__ == "__main__":
    main()
