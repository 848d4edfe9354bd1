"""Tables of robust_eval results (/tmp/search/results.jsonl): per candidate, each condition's walks ok / seeds
and the earliest fall time.  python research/robust_table.py [NAME ...] [--md]"""

from __future__ import annotations

import json
import sys
from collections import OrderedDict
from pathlib import Path


def load(path=Path("/tmp/search/results.jsonl")):
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def per_condition(ev: dict) -> "OrderedDict[str, dict]":
    out: OrderedDict = OrderedDict()
    for r in ev["rows"]:
        c = out.setdefault(r["cond"], {"ok": 0, "n": 0, "falls": [], "extra": []})
        c["n"] += 1
        c["ok"] += bool(r.get("ok"))
        if r.get("fell"):
            c["falls"].append(r["t_fall"])
        if r.get("noise") is not None:
            c["extra"].append(r["noise"])
        if r.get("err"):
            c["extra"].append(r["err"])
    return out


def cell(c: dict) -> str:
    s = f"{c['ok']}/{c['n']}"
    if c["falls"]:
        s += f" (fall {min(c['falls']):.1f} s)"
    return s


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    evs = [e for e in load() if e.get("mode") == "full" and (not args or e.get("name") in args)]
    conds = list(OrderedDict.fromkeys(c for e in evs for c in per_condition(e)))
    print("| condition | " + " | ".join(e["name"] for e in evs) + " |")
    print("| --- |" + " --- |" * len(evs))
    tabs = [per_condition(e) for e in evs]
    for c in conds:
        print(f"| {c} | " + " | ".join(cell(t[c]) if c in t else "-" for t in tabs) + " |")
    print("| **total walked** | " + " | ".join(f"**{e['n_ok']}/{e['n']}**" for e in evs) + " |")
    for e, t in zip(evs, tabs):
        if "default" in t and t["default"]["extra"]:
            x = [v for v in t["default"]["extra"] if isinstance(v, float)]
            print(f"{e['name']}: stride-to-stride omega noise (std of diffs, last 40 strides) "
                  f"max {max(x):.4f} mean {sum(x) / len(x):.4f} rad/s")


if __name__ == "__main__":
    main()
