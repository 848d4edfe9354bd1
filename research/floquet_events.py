"""Issue 28 item 5: which discrete event of a stride changes where the stride map along its dominant eigenvector
has a jump or a kink? Runs the stride at two sizes s (omega_ref deviations) with every step logged and prints
the first differences in the discrete features: touch force above 0, the detector's contact flags, a torque at
the motor limit, the number of contacts of each foot."""

import sys

import mujoco
import numpy as np

from research.floquet_common import gait_and_jacobian, setup

# s_a, s_b: sizes along the dominant eigenvector, or with PUSH=force,k along x_k - x* of a pushed fork
import os

s_a, s_b = float(sys.argv[1]), float(sys.argv[2])
config = sys.argv[3] if len(sys.argv) > 3 else "spring_boom.yaml"
sets = sys.argv[4:] or ["cpg.reset_offset_rad=0.3"]
cfg, w, acfg = setup(config, sets)
local, g, J = gait_and_jacobian(cfg, w, acfg)
ev, V = np.linalg.eig(J)
k = int(np.argmax(abs(ev)))
v = V[:, k].real
iw = g.cond.names.index("omega_ref")
v = v / v[iw]
if os.environ.get("PUSH"):
    from bipedcli.experiments.stability.decay import PUSH_PHASE_RAD
    from research.floquet_common import pushed_fork_omegas
    f_, k_ = os.environ["PUSH"].split(",")
    xs_, _ = pushed_fork_omegas(local, g, float(f_), PUSH_PHASE_RAD, cfg.sweep.push_duration_s, int(k_) + 1)
    v = xs_[int(k_)]
sim = local.sim
cols = list(sim.columns)
m, d = sim.m, sim.d
feet = local.feet


def features():
    ncon = [0, 0]
    for i in range(d.ncon):
        c = d.contact[i]
        for leg, f in enumerate(feet):
            if f in (c.geom1, c.geom2):
                ncon[leg] += 1
    tau = d.actuator_force.copy()
    lim = np.isclose(np.abs(tau), 1.5, atol=1e-9)
    jl = [0] * m.njnt
    for i in range(d.nefc):
        if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT:
            jl[d.efc_id[i]] += 1
    return (tuple(ncon), tuple(sim.det.contact), tuple(lim.astype(int)), tuple(d.sensordata[list(sim.bot.touch_adr)] > 0),
            tuple(jl), tuple(zip(d.efc_type[:d.nefc].tolist(), d.efc_state[:d.nefc].tolist())))


def trace(s):
    rec = []
    orig = sim.run

    def run(duration, **kw):  # one step at a time, the features after each
        n = int(round(duration / local.dt))
        for _ in range(n):
            orig(local.dt, **kw)
            rec.append((sim.time, features()))
            if sim.fell or kw.get("stop_at_phase") is not None and False:
                break
    sim.run = run
    try:
        y = local.stride(g.tmpl, g.x + s * v, g.cond)
    finally:
        sim.run = orig
    return rec, y


def changes(rec, events):
    out, prev = [], None
    for t, f in rec:
        if prev is not None and f != prev:
            e = max((e for e in events if e.time_s <= t + 1e-9), key=lambda e: e.time_s, default=None)
            rel = f"{e.leg}+{(t - e.time_s) * 1e3:.3f} ms" if e else f"t={t:.5f}"
            out.append((rel, [n for n, a, b in zip(("ncon", "det", "limit", "touch>0", "joint_limit", "efc_state"), prev, f) if a != b],
                        prev, f))
        prev = f
    return out


def short(f):
    return (f[0], tuple(map(bool, f[1])), tuple(int(x) for x in f[2]), tuple(bool(x) for x in f[3]), f[4], f[5])


for s in (s_a, s_b):
    rec, y = trace(s)
    print(f"s={s:+.5f}: events", [(e.leg, round(e.time_s, 6), e.aligned) for e in local.events],
          "omega dev", y[iw] - g.x[iw])
    for rel, what, a, b in changes(rec, local.events):
        print("   ", rel, what, short(a), "->", short(b))
