"""Issue 26 item 2: an evolutionary search for a robust paper robot (free boom pitch, eq 17, alpha = 0).

Each candidate (rounded values on a grid: no six-digit parameters) walks the SCREEN below, gated: stage A
(the four conditions today's defaults fail hardest) must walk at least one, else the rest is not run. The
score is the number of screen conditions walked, plus the fraction of each failed walk's duration survived
(a tie-breaker that gives the search a gradient). 25% of the candidates are uniform draws over BOUNDS,
75% mutations (1-4 keys) of one of the 16 best so far.

    python research/robust_search.py N SEED BOOM LOG [START.json] [WORKERS] [entrain]
BOOM: free or locked (robot.boom.pitch; eq 17, alpha = 0 either way); results appended to LOG (JSON lines);
START.json: a list of candidates (dotted keys) to evaluate first (default: today's defaults, rounded).
"""

from __future__ import annotations

import json
import math
import sys
from concurrent.futures import FIRST_COMPLETED, wait
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import robust_eval as R  # noqa: E402

# key: (low, high, grid step)
BOUNDS = {
    "robot.foot_radius_m": (0.02, 0.08, 0.005),
    "robot.torso.com_x_m": (-0.01, 0.03, 0.002),
    "robot.torso.com_z_m": (-0.06, 0.02, 0.005),
    "robot.torso.inertia_kgm2": (0.005, 0.03, 0.001),
    "robot.boom.mass_x_kg": (0.5, 3.0, 0.1),
    "robot.boom.mass_z_kg": (0.0, 2.0, 0.1),
    "robot.boom.bearing_damping": (0.0, 0.05, 0.005),
    "pd.kp_hip": (4.0, 15.0, 0.5),
    "pd.kd_hip": (0.05, 0.4, 0.01),
    "pd.kp_knee": (4.0, 20.0, 0.5),
    "pd.kd_knee": (0.01, 0.1, 0.005),
    "cpg.hip_offset_rad": (-0.3, 0.1, 0.02),
    "cpg.coupling_gain": (0.5, 5.0, 0.1),
    "cpg.reference_gain": (3.0, 20.0, 0.5),
    "heel_strike.on_threshold_n": (0.5, 3.0, 0.1),
    "heel_strike.min_air_s": (0.02, 0.08, 0.005),
    "heel_strike.refractory_s": (0.1, 0.2, 0.01),
    "first_step.front_hip_rad": (0.0, 0.4, 0.01),
    "first_step.front_knee_rad": (0.0, 0.3, 0.01),
    "first_step.rear_hip_rad": (-0.3, 0.05, 0.01),
    "first_step.rear_knee_rad": (0.0, 0.3, 0.01),
    "first_step.settle_s": (0.05, 0.3, 0.01),
    "first_step.shift_front_hip_rad": (-0.4, 0.1, 0.01),
    "first_step.shift_rear_hip_rad": (-0.4, 0.1, 0.01),
    "first_step.shift_rear_knee_rad": (0.1, 1.0, 0.01),
    "first_step.shift_s": (0.1, 0.4, 0.01),
    "first_step.swing_s": (0.06, 0.3, 0.01),
    "first_step.swing_knee_rad": (0.2, 1.2, 0.01),
}

D = 20.0
STAGE_A = [
    {"name": "default60", "seed": 1, "dur": 60.0, "check": "entrain"},  # a gait that drifts over 60 s is no gait
    {"name": "K0.2", "set": {"cpg.adaptation_gain": 0.2}, "seed": 1, "dur": 60.0, "check": "entrain"},
    {"name": "csv", "rec": "csv", "seed": 1, "dur": D},
    {"name": "hardware", "set": R.HARDWARE, "seed": 1, "dur": D},
    {"name": "com_x+0.01", "shift": {"robot.torso.com_x_m": 0.01}, "seed": 1, "dur": D},
]
STAGE_B = [
    {"name": "mot", "rec": "mot", "seed": 1, "dur": D},
    {"name": "stop", "set": {"sim.stop_at_s": 10.0}, "seed": 1, "dur": 16.5, "check": "stop"},
    {"name": "seesaw", "set": {"terrain.kind": "seesaw"}, "seed": 1, "dur": 20.0, "check": "seesaw"},
    {"name": "com_x-0.01", "shift": {"robot.torso.com_x_m": -0.01}, "seed": 2, "dur": D},
    {"name": "com_z+0.01", "shift": {"robot.torso.com_z_m": 0.01}, "seed": 2, "dur": D},
    {"name": "com_z-0.01", "shift": {"robot.torso.com_z_m": -0.01}, "seed": 2, "dur": D},
    {"name": "K0.2s2", "set": {"cpg.adaptation_gain": 0.2}, "seed": 2, "dur": 30.0},
    {"name": "csv_s2", "rec": "csv", "seed": 2, "dur": D},
    {"name": "hardware_s2", "set": R.HARDWARE, "seed": 2, "dur": D},
    {"name": "mass_xx0.75", "scale": {"robot.boom.mass_x_kg": 0.75}, "seed": 3, "dur": D},
    {"name": "friction1.2", "set": {"robot.foot_friction": 1.2}, "seed": 3, "dur": D},
    {"name": "tc0.006", "set": {"robot.contact_timeconst_s": 0.006}, "seed": 3, "dur": D},
    {"name": "kp_kneex1.1", "scale": {"pd.kp_knee": 1.1}, "seed": 3, "dur": D},
    {"name": "fixed6", "set": {"cpg.adaptation": False, "cpg.omega0_rad_s": 6.0}, "seed": 1, "dur": 12.0},
    {"name": "fixed8", "set": {"cpg.adaptation": False, "cpg.omega0_rad_s": 8.0}, "seed": 1, "dur": 12.0},
]
N_SCREEN = len(STAGE_A) + len(STAGE_B)
# the locked boom walks the screen easily but at the wrong period: its gate is the entrained gait first
STAGE_A_ENTRAIN = [
    {"name": "default", "seed": 1, "dur": 25.0, "check": "entrain"},
    {"name": "K0.2", "set": {"cpg.adaptation_gain": 0.2}, "seed": 1, "dur": 30.0, "check": "entrain"},
    {"name": "K0.8", "set": {"cpg.adaptation_gain": 0.8}, "seed": 2, "dur": 25.0, "check": "entrain"},
]


def score_candidate(cand: dict, entrain_gate: bool = False) -> dict:
    """Walk the screen (stage B only if stage A walks one); the score and the rows. ``entrain_gate``: stage A is
    the entrained gait (period and omega within 3%) at K 0.5, 0.2, 0.8, all three required, then the screen."""
    if entrain_gate:
        rows = [R.run_one({"cand": cand, "cond": c}) for c in STAGE_A_ENTRAIN]
        if all(r.get("ok") for r in rows):
            rows += [R.run_one({"cand": cand, "cond": c}) for c in STAGE_A + STAGE_B if c["name"] != "default"]
    else:
        rows = [R.run_one({"cand": cand, "cond": c}) for c in STAGE_A]
        if any(r.get("ok") for r in rows):
            rows += [R.run_one({"cand": cand, "cond": c}) for c in STAGE_B]
    conds = {c["name"]: c for c in STAGE_A + STAGE_B + STAGE_A_ENTRAIN}
    score = 0.0
    for r in rows:
        if r.get("ok"):
            score += 1.0
        elif r.get("t_fall"):
            score += 0.5 * min(1.0, r["t_fall"] / conds[r["cond"]]["dur"])
        elif conds[r["cond"]].get("check") == "entrain" and r.get("period"):  # walked, not entrained: how far
            err = max(abs(r["period"] - R.PERIOD) / R.PERIOD, abs(r["omega"] - R.OMEGA) / R.OMEGA)
            score += 0.5 + 0.4 * max(0.0, 1.0 - err / 0.2)
    # the gait constraint: the default walk's period within 3% of 0.387 s (a soft penalty)
    per = next((r.get("period") for r in rows if r["cond"] in ("default", "default60") and not r.get("t_fall")
                and (r["cond"] == "default60" or entrain_gate)), None)
    if per is not None and abs(per - R.PERIOD) / R.PERIOD > 0.03:
        score -= 8.0 * min(1.0, (abs(per - R.PERIOD) / R.PERIOD - 0.03) / 0.10)
    return {"cand": cand, "score": round(score, 3), "n_ok": sum(bool(r.get("ok")) for r in rows),
            "period": per, "rows": [{k: r.get(k) for k in ("cond", "ok", "t_fall", "period", "omega")} for r in rows]}


def snap(key: str, v: float) -> float:
    lo, hi, step = BOUNDS[key]
    v = min(max(v, lo), hi)
    return round(round(v / step) * step, 6)


def draw(rng) -> dict:
    return {k: snap(k, rng.uniform(lo, hi)) for k, (lo, hi, _) in BOUNDS.items()}


def mutate(rng, parent: dict) -> dict:
    child = dict(parent)
    for k in rng.choice(list(BOUNDS), size=int(rng.integers(1, 5)), replace=False):
        lo, hi, step = BOUNDS[k]
        child[k] = snap(k, child.get(k, (lo + hi) / 2) + rng.normal(0, 0.12 * (hi - lo)))
    return child


def rounded_defaults() -> dict:
    from bipedcli import api
    cfg = api.config()
    out = {}
    for k in BOUNDS:
        if k == "robot.foot_radius_m":
            out[k] = 0.02
            continue
        obj = cfg
        for part in k.split("."):
            obj = getattr(obj, part)
        out[k] = snap(k, float(obj))
    return out


def main() -> None:
    n, seed, boom, log = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], Path(sys.argv[4])
    starts = json.loads(Path(sys.argv[5]).read_text()) if len(sys.argv) > 5 else [rounded_defaults()]
    workers = int(sys.argv[6]) if len(sys.argv) > 6 else 2
    gate = len(sys.argv) > 7 and sys.argv[7] == "entrain"
    fixed = {"robot.boom.pitch": boom, "cpg.reset_offset_rad": 0.0}
    starts = [dict(c, **fixed) for c in starts]
    rng = np.random.default_rng(seed)
    done: list[dict] = []
    if log.exists():
        done = [json.loads(line) for line in log.read_text().splitlines() if line.strip()]
    for rec in R.RECORDINGS:
        R.weights(rec)
    queue = list(starts)
    with R.pool(workers) as p:
        running = set()
        submitted = 0
        while submitted < n or running:
            while submitted < n and len(running) < 2 * workers:
                if queue:
                    cand = queue.pop(0)
                else:
                    best = sorted(done, key=lambda e: -e["score"])[:16]
                    if not best or rng.random() < 0.25:
                        cand = draw(rng) if rng.random() < 0.4 else mutate(rng, mutate(rng, best[0]["cand"]))
                    else:
                        w = np.array([e["score"] for e in best])
                        w = w - w.min() + 0.5
                        parent = best[int(rng.choice(len(best), p=w / w.sum()))]["cand"]
                        cand = mutate(rng, parent)
                    cand = dict(cand, **fixed)
                running.add(p.submit(score_candidate, cand, gate))
                submitted += 1
            finished, running = wait(running, return_when=FIRST_COMPLETED)
            for f in finished:
                e = f.result()
                done.append(e)
                with open(log, "a") as fh:
                    fh.write(json.dumps(e) + "\n")
                best = max(done, key=lambda x: x["score"])
                print(f"[{len(done)}] score {e['score']:.2f} ok {e['n_ok']}/{N_SCREEN} per {e['period']} "
                      f"| best {best['score']:.2f} ({best['n_ok']})", flush=True)


if __name__ == "__main__":
    main()
