"""Which keys trade robustness against push tolerance: from the robust candidate, one key at a time back to
today's default value; each point's screen score (robust_search.score_candidate) and D from a coarse sweep
(sweep.phase_step_rad 0.5; on the defaults it gives D 0.258 against 0.25 at 0.1 rad).

    python research/robust_vs_push.py CANDIDATE.json KEY [KEY ...]     (2 workers)
    python research/robust_vs_push.py CANDIDATE.json KEY=V1,V2 KEY2=W1,W2   (a grid around the candidate)
"""

from __future__ import annotations

import json
import sys
from concurrent.futures import as_completed
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import robust_eval as R  # noqa: E402
import robust_search as S  # noqa: E402


def point(task) -> dict:
    from bipedcli import api
    name, cand = task
    values = {k: v for k, v in cand.items()}
    cfg = api.config(**values, **{"sweep.phase_step_rad": 0.5})
    try:
        score = api.sweep(R.weights("demo"), cfg, workers=1)[0]["score"]
    except api.BipedError as exc:  # the warm-up walk (seed 0) fell: nothing to push
        score = {"D": None, "ours": str(exc)[:80]}
    e = S.score_candidate(cand)
    return {"name": name, "D": score["D"], "ours": score["ours"], "screen": e["score"],
            "n_ok": e["n_ok"], "failed": [r["cond"] for r in e["rows"] if not r["ok"]]}


def main() -> None:
    from bipedcli import api
    cand = json.loads(Path(sys.argv[1]).read_text())[0]["set"]
    d = api.config()
    tasks = []
    grid = [a for a in sys.argv[2:] if "=" in a]
    if grid:
        import itertools
        keys = [a.split("=")[0] for a in grid]
        for vals in itertools.product(*[[float(v) for v in a.split("=")[1].split(",")] for a in grid]):
            tasks.append((" ".join(f"{k}={v}" for k, v in zip(keys, vals)), dict(cand, **dict(zip(keys, vals)))))
    for key in [a for a in sys.argv[2:] if "=" not in a]:
        v = d
        for part in key.split("."):
            v = getattr(v, part)
        tasks.append((f"{key}={v}", dict(cand, **{key: v})))
    with R.pool(2) as p:
        for f in as_completed([p.submit(point, t) for t in tasks]):
            print(json.dumps(f.result()), flush=True)


if __name__ == "__main__":
    main()
