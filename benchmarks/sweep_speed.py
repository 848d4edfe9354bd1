"""The full default push sweep: wall time and trials per second, before and after, side by side in one run.

    python benchmarks/sweep_speed.py [--baseline REV] [--workers N] [--set KEY=VALUE ...]

"after" is this checkout (C kernel, and with --python the pure-Python loop too);
"before" is git revision REV (default: the merge-base with main), exported into a
temporary directory with its own C kernel built in place. Each side runs the same
sweep (default config unless --set) into a fresh store with N workers; the table
compares wall time (whole sweep, warm-up walk included), the trial phase's trials per
second, and a hash of the resulting sweep table (the same table on both sides). The
last line is a JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

SIDE = textwrap.dedent("""
    import hashlib, json, sys, tempfile, time
    try:  # the layered package
        from bipedcli.settings.config import load_config
        from bipedcli.inputs.demonstration import load_demonstration
        from bipedcli.inputs.learn import learn
        from bipedcli.infra.paths import DEFAULT_DEMO
        import bipedcli.sim.loop as simulation
        from bipedcli.experiments.sweep import run_sweep
    except ImportError:  # a revision before the layers (one module per concept at the top)
        from bipedcli.config import load_config
        from bipedcli.demonstration import load_demonstration
        from bipedcli.learn import learn
        from bipedcli.paths import DEFAULT_DEMO
        import bipedcli.simulation as simulation
        from bipedcli.sweep import run_sweep
    sets, workers = json.loads(sys.argv[1]), int(sys.argv[2])
    cfg = load_config(None, sets)
    weights = learn(cfg, load_demonstration(DEFAULT_DEMO, cfg.demo)).weights
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        s, df = run_sweep(cfg, weights, tmp, workers=workers)
        wall = time.perf_counter() - t0
    print(json.dumps({"wall_s": wall, "trial_wall_s": s["trial_wall_time_s"], "trials": s["trials_run"],
                      "table": hashlib.sha256(df.to_csv(index=False).encode()).hexdigest()[:16],
                      "kernel": simulation.KERNEL is not None, "module": simulation.__file__}))
""")

BUILD = textwrap.dedent("""
    import sys
    from setuptools import Extension, setup
    setup(name="baseline", script_args=["build_ext", "--inplace", "-q"],
          ext_modules=[Extension(sys.argv[1], [sys.argv[2]], extra_compile_args=["-O2", "-ffp-contract=off"])])
""")


def _export(rev: str, dest: Path) -> Path:
    """git archive REV into dest, with its C kernel built in place."""
    archive = dest / "src.tar"
    subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", "-o", str(archive), rev], check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(dest / "src", filter="data")
    src = dest / "src"
    rel = "bipedcli/sim" if (src / "bipedcli" / "sim" / "_cpgloop.c").is_file() else "bipedcli"  # layers or not
    build = dest / "build" / rel  # outside the tree: setuptools would read its pyproject.toml
    build.mkdir(parents=True)
    shutil.copy(src / rel / "_cpgloop.c", build)
    subprocess.run([sys.executable, "-c", BUILD, rel.replace("/", ".") + "._cpgloop", f"{rel}/_cpgloop.c"],
                   cwd=dest / "build", check=True, capture_output=True)
    for lib in build.glob("_cpgloop*"):
        if lib.suffix != ".c":
            shutil.copy(lib, src / rel)
    return src


def _side(path: Path | None, sets: list[str], workers: int, pure: bool = False) -> dict:
    env = dict(os.environ)
    env.pop("BIPEDCLI_PURE_PYTHON", None)
    if pure:
        env["BIPEDCLI_PURE_PYTHON"] = "1"
    if path is not None:
        env["PYTHONPATH"] = str(path)
    out = subprocess.run([sys.executable, "-c", SIDE, json.dumps(sets), str(workers)], env=env, check=True,
                         capture_output=True, text=True, cwd=path or ROOT)
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert Path(r["module"]).is_relative_to(path or ROOT), r["module"]  # the intended checkout ran
    assert r["kernel"] != pure, "the C kernel was expected" if not pure else "the pure-Python loop was expected"
    return r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=None, help="git revision of 'before' (default: merge-base with main)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--set", action="append", default=[], help="config override for both sides")
    ap.add_argument("--python", action="store_true", help="also run this checkout's pure-Python loop")
    ap.add_argument("--rounds", type=int, default=2, help="interleaved rounds; the fastest of each side is kept")
    args = ap.parse_args()
    rev = args.baseline or subprocess.run(["git", "-C", str(ROOT), "merge-base", "HEAD", "main"], check=True,
                                          capture_output=True, text=True).stdout.strip()
    rows: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        base = _export(rev, Path(tmp))
        sides = {f"before ({rev[:8]}, C kernel)": (base, False), "after (C kernel)": (None, False)}
        if args.python:
            sides.update({f"before ({rev[:8]}, pure Python)": (base, True), "after (pure Python)": (None, True)})
        for _ in range(args.rounds):
            for name, (path, pure) in sides.items():
                r = _side(path, args.set, args.workers, pure)
                if name not in rows or r["wall_s"] < rows[name]["wall_s"]:
                    if name in rows and r["table"] != rows[name]["table"]:
                        raise SystemExit(f"{name}: the table changed between rounds")
                    rows[name] = r
    print(f"sweep {' '.join(args.set) or '(default config)'} on {args.workers} worker(s), best of {args.rounds} interleaved round(s)")
    print(f"{'':32} {'wall s':>8} {'trials':>7} {'trials/s':>9} {'table':>17}")
    for name, r in rows.items():
        r["trials_per_s"] = r["trials"] / r["trial_wall_s"]
        print(f"{name:32} {r['wall_s']:8.1f} {r['trials']:7d} {r['trials_per_s']:9.1f} {r['table']:>17}")
    tables = {r["table"] for r in rows.values()}
    print("same table on every side:", len(tables) == 1)
    b, a = rows[f"before ({rev[:8]}, C kernel)"], rows["after (C kernel)"]
    print(json.dumps({"baseline": rev, "workers": args.workers, "before_wall_s": round(b["wall_s"], 2),
                      "after_wall_s": round(a["wall_s"], 2), "before_trials_per_s": round(b["trials_per_s"], 1),
                      "after_trials_per_s": round(a["trials_per_s"], 1),
                      "speedup": round(a["trials_per_s"] / b["trials_per_s"], 3), "same_table": len(tables) == 1,
                      **({"python": {k: round(r["trials_per_s"], 1) for k, r in rows.items() if "Python" in k}}
                         if args.python else {})}))


if __name__ == "__main__":
    main()
