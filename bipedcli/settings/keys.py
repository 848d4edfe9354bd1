"""Every config key as a user sees it (``biped config``): its value, unit, whether the paper gives it or it is
our assumption (and why), and what it does."""

from __future__ import annotations

from dataclasses import dataclass

from bipedcli.settings.assumptions import leaves, show, value_at
from bipedcli.settings.config import Config

#: units read off the key's suffix (the config's naming rule: a quantity's unit ends its name)
UNITS = (("_kg_m3", "kg/m^3"), ("_rad_s", "rad/s"), ("_nms", "N m s/rad"), ("_nm", "N m"), ("_rad", "rad"),
         ("_deg", "deg"), ("_hz", "Hz"), ("_s", "s"), ("_n", "N"), ("_m", "m"))


@dataclass
class Key:
    key: str
    value: object
    unit: str
    source: str  # "paper" | "ours" | "" (a setting neither: paths, switches of ours that are not assumptions)
    why: str  # where the paper gives it, or what it does not say
    description: str


def unit_of(key: str) -> str:
    leaf = key.rsplit(".", 1)[-1]
    return next((u for suffix, u in UNITS if leaf.endswith(suffix)), "")


def keys(cfg: Config | None = None, prefix: str = "") -> list[Key]:
    """Every leaf key (under ``prefix``) with its value in ``cfg`` (default: the defaults)."""
    tree = (cfg or Config()).model_dump(mode="json")
    out = []
    for key, info in leaves():
        if prefix and not (key == prefix or key.startswith(prefix.rstrip(".") + ".")):
            continue
        extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
        source = "paper" if "paper" in extra else "ours" if "assumption" in extra else ""
        why = str(extra.get("paper") or extra.get("assumption") or "")
        out.append(Key(key, value_at(tree, key), unit_of(key), source, why, info.description or ""))
    return out


def table(rows: list[Key]) -> list[str]:
    """Lines for a terminal: key, value, unit, paper/ours, then the description and why on the next line."""
    width = max((len(r.key) for r in rows), default=10)
    lines = []
    for r in rows:
        lines.append(f"{r.key:<{width}}  {show(r.value):<12} {r.unit:<9} {r.source or '-':<5}")
        text = "; ".join(t for t in (r.description, ("paper: " if r.source == "paper" else "ours: " if r.why else "")
                                     + r.why) if t)
        if text:
            lines.append(f"{'':<{width}}    {text}")
    return lines
