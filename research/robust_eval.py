"""Issue 26 item 2: the robustness set as a fast evaluator (screen first, full set for survivors).

A candidate is a dict of config overrides on top of the defaults (the paper's robot: free boom pitch,
eq 17 with alpha = 0). A condition is (name, extra overrides, recording, seed, duration, check); the
extra overrides of the model margins are relative to the candidate's own values (scale / shift).

    python research/robust_eval.py screen CAND.json      # the hard conditions, short, early rejection
    python research/robust_eval.py full CAND.json        # the whole set, seeds 1..10, 60 s
CAND.json: {"name": ..., "set": {dotted key: value}} or a list of those. Results as JSON lines on stdout
and appended to /tmp/search/results.jsonl.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

DATA = Path("/work/shared/data")
RECORDINGS = {
    "demo": None,  # the bundled demonstration
    "csv": DATA / "opensim-subject01/subject01_walk1_15s_angles.csv",
    "mot": DATA / "opensim-subject01/subject01_walk1_ik.mot",
    # subject01_walk1_15s.trc: not read by the learner (marker clusters, no joint-centre markers for demo.markers.*)
    "moore": DATA / "moore2015-subject7/rawdata.txt",
}
HARDWARE = {"cpg.reset_offset_rad": 0.8, "cpg.omega0_rad_s": 5.71, "cpg.anneal": True, "cpg.anneal_k0": 0.05}
PERIOD, OMEGA = 0.387, 8.12
OUT = Path("/tmp/search")

_WEIGHTS: dict = {}


def weights(rec: str):
    """The weights learned from a recording with the default learning settings (cached per process and on disk)."""
    if rec in _WEIGHTS:
        return _WEIGHTS[rec]
    from bipedcli import api
    from bipedcli.core.weights import WeightFile
    cache = OUT / "weights" / f"{rec}.json"
    if cache.exists():
        w = WeightFile.model_validate_json(cache.read_text())
    else:
        res = api.learn(api.config(), RECORDINGS[rec])
        w = res.weights
        cache.parent.mkdir(parents=True, exist_ok=True)
        tmp = cache.with_suffix(".tmp")
        tmp.write_text(w.model_dump_json())
        tmp.replace(cache)
    _WEIGHTS[rec] = w
    return w


def base_value(cand: dict, key: str):
    from bipedcli import api
    cfg = api.config(**{k: v for k, v in cand.items() if not k.startswith("_")})
    obj = cfg
    for part in key.split("."):
        obj = getattr(obj, part)
    return obj


def run_one(task: dict) -> dict:
    """One walk: task = {cand, cond: {name, set, scale, shift, rec, seed, dur, check}}."""
    from bipedcli import api
    from bipedcli.sim.loop import WalkSimulation
    cand, cond = task["cand"], task["cond"]
    values = {k: v for k, v in cand.items() if not k.startswith("_")}
    for k, f in cond.get("scale", {}).items():
        values[k] = base_value(cand, k) * f
    for k, d in cond.get("shift", {}).items():
        values[k] = base_value(cand, k) + d
    values.update(cond.get("set", {}))
    values["sim.log_every"] = 20
    values["seed"] = cond["seed"]
    out = {"cond": cond["name"], "seed": cond["seed"]}
    try:
        cfg = api.config(**values)
        w = weights(cond.get("rec", "demo"))
        t0 = time.perf_counter()
        sim = WalkSimulation(cfg, w)
        sim.run(cond["dur"], log_every=20)
    except Exception as exc:  # a config the schema refuses, a broken model
        out.update(ok=False, err=f"{type(exc).__name__}: {str(exc).splitlines()[0][:200]}")
        return out
    periods = sim.step_periods()
    last = periods[-20:]
    out.update(fell=sim.fell, t_fall=sim.fall_time, reason=sim.fall_reason or None, n=len(sim.strikes),
               period=float(last.mean()) if last.size else None, omega=float(sim.ctrl.omega_ref),
               wall=round(time.perf_counter() - t0, 2))
    if sim.fell:
        log = sim.log_array()
        if log.shape[0]:
            out["pitch_fall"] = round(float(log[-1, sim.columns.index("torso_pitch")]), 3)
    ok = not sim.fell and sim.t_cpg is not None
    check = cond.get("check")
    if check == "entrain" and ok:
        ok = (out["period"] is not None and abs(out["period"] - PERIOD) / PERIOD <= 0.03
              and abs(out["omega"] - OMEGA) / OMEGA <= 0.03)
    elif check == "stop":
        s = sim.stop_summary()
        out["stopped"] = s.get("stopped")
        ok = bool(s.get("stopped"))
    elif check == "seesaw":
        s = sim.terrain_summary()
        out["crossed"] = s.get("crossed_feature")
        ok = ok and bool(s.get("crossed_feature"))
    elif check == "noise" and ok:
        om = np.array([s.omega_after for s in sim.strikes])
        # stride to stride: every second strike (the same leg)
        stride = om[-81::2] if om.size >= 81 else om[1::2]
        out["noise"] = float(np.std(np.diff(stride))) if stride.size > 2 else None
    out["ok"] = bool(ok)
    return out


def margins() -> list[dict]:
    m = [{"name": f"com_x{d:+.2f}", "shift": {"robot.torso.com_x_m": d}} for d in (-0.01, 0.01)]
    m += [{"name": f"com_z{d:+.2f}", "shift": {"robot.torso.com_z_m": d}} for d in (-0.01, 0.01)]
    for k in ("robot.boom.mass_x_kg", "robot.boom.mass_z_kg"):
        m += [{"name": f"{k.split('.')[-1]}x{f}", "scale": {k: f}} for f in (0.75, 1.25)]
    for k in ("pd.kp_hip", "pd.kd_hip", "pd.kp_knee", "pd.kd_knee"):
        m += [{"name": f"{k.split('.')[-1]}x{f}", "scale": {k: f}} for f in (0.9, 1.1)]
    m += [{"name": f"friction{f}", "set": {"robot.foot_friction": f}} for f in (0.8, 1.2)]
    m += [{"name": f"tc{f}", "set": {"robot.contact_timeconst_s": f}} for f in (0.003, 0.006)]
    return m


def screen_conditions(dur: float = 20.0) -> list[list[dict]]:
    """Stages, cheapest and most discriminating first: a candidate failing a stage is not run further."""
    fixed = [{"name": f"fixed{w}", "set": {"cpg.adaptation": False, "cpg.omega0_rad_s": float(w)}, "seed": 1, "dur": 12}
             for w in (5, 6, 7, 8)]
    s1 = [{"name": "K0.2", "set": {"cpg.adaptation_gain": 0.2}, "seed": 1, "dur": dur},
          {"name": "csv", "rec": "csv", "seed": 1, "dur": dur},
          {"name": "stop", "set": {"sim.stop_at_s": 10.0}, "seed": 1, "dur": 16.5, "check": "stop"},
          {"name": "hardware", "set": HARDWARE, "seed": 1, "dur": dur}]
    s2 = fixed + [{"name": "seesaw", "set": {"terrain.kind": "seesaw"}, "seed": 1, "dur": 20, "check": "seesaw"}]
    s2 += [dict(c, seed=1, dur=dur) for c in margins()[:4]]
    s3 = [{"name": "mot", "rec": "mot", "seed": 1, "dur": dur},
          {"name": "K0.8", "set": {"cpg.adaptation_gain": 0.8}, "seed": 2, "dur": dur},
          {"name": "K0.2s2", "set": {"cpg.adaptation_gain": 0.2}, "seed": 2, "dur": dur}]
    s3 += [dict(c, seed=2, dur=dur) for c in margins()[4:]]
    return [s1, s2, s3]


def full_conditions(seeds=range(1, 11), dur: float = 60.0) -> list[dict]:
    conds = [{"name": "default", "check": "noise"}]
    conds += [{"name": f"K{k}", "set": {"cpg.adaptation_gain": k}, "check": "entrain"} for k in (0.2, 0.5, 0.8)]
    conds += [{"name": r, "rec": r} for r in ("csv", "mot", "moore")]
    conds += [{"name": "seesaw", "set": {"terrain.kind": "seesaw"}, "check": "seesaw", "dur": 30.0},
              {"name": "stop", "set": {"sim.stop_at_s": 20.0}, "check": "stop", "dur": 26.5},
              {"name": "hardware", "set": HARDWARE}]
    conds += margins()
    return [dict({"dur": dur}, **c, seed=s) for c in conds for s in seeds]


def evaluate(pool, cand: dict, stages: list[list[dict]], stop_early: bool = True) -> dict:
    res = []
    for stage in stages:
        rows = list(pool.map(run_one, [{"cand": cand, "cond": c} for c in stage]))
        res += rows
        if stop_early and not all(r.get("ok") for r in rows):
            break
    n_ok = sum(bool(r.get("ok")) for r in res)
    return {"cand": cand, "n_ok": n_ok, "n": len(res), "rows": res,
            "passed": n_ok == sum(len(s) for s in stages)}


def pool(workers: int = 2):
    return ProcessPoolExecutor(workers, mp_context=get_context("spawn"))


def load_cands(path: str) -> list[dict]:
    data = json.loads(Path(path).read_text())
    return data if isinstance(data, list) else [data]


def summary_line(name: str, ev: dict) -> str:
    bad = [f"{r['cond']}/s{r['seed']}@{r.get('t_fall') or r.get('err', 'x')}" for r in ev["rows"] if not r.get("ok")]
    return f"{name}: {ev['n_ok']}/{ev['n']} ok; failed: {' '.join(bad[:12])}"


def main() -> None:
    mode, path = sys.argv[1], sys.argv[2]
    OUT.mkdir(parents=True, exist_ok=True)
    for rec in RECORDINGS:  # learn once, in this process, before the pool forks
        weights(rec)
    with pool() as p:
        for c in load_cands(path):
            cand = dict(c["set"])
            stages = screen_conditions() if mode == "screen" else [full_conditions()]
            ev = evaluate(p, cand, stages, stop_early=(mode == "screen"))
            ev["name"] = c.get("name")
            ev["mode"] = mode
            with open(OUT / "results.jsonl", "a") as f:
                f.write(json.dumps(ev) + "\n")
            print(summary_line(c.get("name"), ev), flush=True)


if __name__ == "__main__":
    main()
