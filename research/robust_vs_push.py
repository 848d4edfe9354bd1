"""Which keys trade robustness against push tolerance: from the robust candidate, one key at a time back to
today's default value; each point's screen score (robust_search.score_candidate) and D from a coarse sweep
(sweep.phase_step_rad 0.5; on the defaults it gives D 0.258 against 0.25 at 0.1 rad).

    python research/robust_vs_push.py CANDIDATE.json KEY [KEY ...]     (2 workers)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import robust_eval as R  # noqa: E402
import robust_search as S  # noqa: E402


def point(task) -> dict:
    from bipedcli import api
    name, cand = task
    values = {k: v for k, v in cand.items()}
    cfg = api.config(**values, **{"sweep.phase_step_rad": 0.5})
    summary, _ = api.sweep(R.weights("demo"), cfg, workers=1)
    e = S.score_candidate(cand)
    return {"name": name, "D": summary["score"]["D"], "ours": summary["score"]["ours"], "screen": e["score"],
            "n_ok": e["n_ok"], "failed": [r["cond"] for r in e["rows"] if not r["ok"]]}


def main() -> None:
    from bipedcli import api
    cand = json.loads(Path(sys.argv[1]).read_text())[0]["set"]
    d = api.config()
    tasks = []
    for key in sys.argv[2:]:
        v = d
        for part in key.split("."):
            v = getattr(v, part)
        tasks.append((f"{key}={v}", dict(cand, **{key: v})))
    with R.pool(2) as p:
        for out in p.map(point, tasks):
            print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
