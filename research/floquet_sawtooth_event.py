"""Issue 28 item 5: which event of the stride crosses a grid point between touchdown phases 0.55 and 0.6 (where max
|lambda| jumps from 0.751 to 0.885)? One stride at each phase's fixed point, every step logged: the discrete
features (contacts per foot, the detector's flags, the touch force above 0, the constraint solver's state of every
constraint) and when they change, relative to the last touchdown."""

import os
import sys

import mujoco
import numpy as np

import bipedcli.experiments.stability.walker as walker_mod
from bipedcli.experiments.stability.forks import Payload, Runner
from bipedcli.experiments.stability.gaits import find_gaits
from bipedcli.experiments.stability.walker import Walker
from research.floquet_common import setup

cfg, w, acfg = setup("spring_boom.yaml", ["cpg.reset_offset_rad=0.3"] + sys.argv[1:])
out = {}
for lag in [float(a) for a in os.environ.get("LAGS", "1.55,1.6").split(",")]:
    walker_mod.DETECTION_LAG_STEPS = lag
    local = Walker(cfg, w, acfg)

    class _R(Runner):
        def points(self, tmpl, cond, xs, local_=None):
            return [local.stride(tmpl, np.asarray(x, float), cond) for x in xs]

    with _R(Payload.of(cfg, w, acfg), None, 1) as runner:
        g = find_gaits(cfg, w, acfg, runner, local)["phase_reset"]
    sim, d = local.sim, local.sim.d
    rec = []
    orig = sim.run

    def run(duration, **kw):
        for _ in range(int(round(duration / local.dt))):
            orig(local.dt, **kw)
            f = (d.ncon, tuple(sim.det.contact), tuple(d.sensordata[list(sim.bot.touch_adr)] > 0),
                 tuple(d.efc_state[:d.nefc].tolist()))
            rec.append((sim.time, f))
    sim.run = run
    local.stride(g.tmpl, g.x, g.cond)
    sim.run = orig
    evs = list(local.events)
    lines, prev = [], None
    for t, f in rec:
        if prev is not None and f != prev:
            e = max((e for e in evs if e.time_s <= t + 1e-9), key=lambda e: e.time_s, default=None)
            rel = f"{e.leg}+{(t - e.time_s) / local.dt:.2f} steps" if e else f"t={t:.5f}"
            lines.append(f"{rel}: {prev} -> {f}")
        prev = f
    out[lag] = lines
    print(f"phase {lag - 1:.2f}: {len(lines)} changes", flush=True)
for lag, lines in out.items():
    print(f"--- phase {lag - 1:.2f}")
    print("\n".join(lines))
