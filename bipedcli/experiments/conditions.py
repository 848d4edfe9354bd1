"""A robustness set (``configs/robustness.yaml``): named conditions, each a list of overrides, some relative to the
config under test, and what a walk must do under it; the verdict on one walk and the summary over a set.

Pure: no simulation and no files written (``runs.robustness`` walks the conditions, ``graphics.robustness`` draws
the grid). A value of an override is absolute or relative: ``{add: x}``, ``{times: x}`` (to the config's value of
that key) or ``{times: x, of: KEY}`` (to another key's value).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, model_validator

from bipedcli.infra.errors import BipedError
from bipedcli.settings.base import Float, Int, _Strict
from bipedcli.settings.config import (
    Config,
    bundled_config,
    flatten,
    format_validation_error,
    load_config,
    read_yaml_file,
)

DEFAULT_SET = "robustness.yaml"  # bundled: configs/robustness.yaml
PASSES = ("walk", "crossed", "stopped")


class Check(_Strict):
    step_period_s: Float | None = Field(None, gt=0, description="the walk's final step period must be within "
                                        "tolerance of this (s)")
    omega_rad_s: Float | None = Field(None, gt=0, description="the final omega must be within tolerance of this")
    tolerance: Float = Field(0.03, gt=0, le=1, description="relative: 0.03 = 3 %")


class Condition(_Strict):
    name: str = Field(min_length=1, max_length=80)
    description: str = ""
    overrides: dict[str, Any] = {}
    overrides_from: str | None = Field(None, description="a config file whose keys are this condition's overrides")
    recordings: bool = Field(False, description="one condition per recording at hand (its demo.path)")
    passes: Literal["walk", "crossed", "stopped"] = "walk"
    check: Check | None = None


class QuickSettings(_Strict):
    seeds: Int = Field(2, ge=1, le=1000)
    duration_s: Float = Field(25.0, gt=0, le=3600)


class RobustnessSet(_Strict):
    name: str = Field("robustness", min_length=1, max_length=80)
    description: str = ""
    seeds: Int = Field(10, ge=1, le=1000, description="seeds 1..N for every condition")
    duration_s: Float = Field(60.0, gt=0, le=3600)
    quick: QuickSettings = QuickSettings()
    conditions: list[Condition] = Field(min_length=1)

    @model_validator(mode="after")
    def _unique(self) -> "RobustnessSet":
        seen = set()
        for c in self.conditions:
            if c.name in seen:
                raise ValueError(f"condition {c.name!r} is named twice")
            seen.add(c.name)
        return self


def load_set(path: str | Path | None = None) -> RobustnessSet:
    """A robustness set file (YAML, strict; the bundled ``robustness.yaml`` by default): one-line errors.
    A relative ``overrides_from`` is taken from the set file's folder, else as a bundled config's name."""
    src = bundled_config(path if path is not None else DEFAULT_SET)
    raw = read_yaml_file(Path(src), "robustness set file")
    if not isinstance(raw, dict):
        raise BipedError(f"robustness set file {src} must hold a mapping (name, seeds, duration_s, conditions)")
    try:
        rset = RobustnessSet.model_validate(raw)
    except ValidationError as err:
        raise BipedError(f"robustness set file {src}: " + format_validation_error(err).replace("config key", "key")) \
            from None
    for c in rset.conditions:
        if c.overrides_from is not None and not Path(c.overrides_from).is_absolute():
            here = Path(src).parent / c.overrides_from
            c.overrides_from = str(here if here.exists() else bundled_config(c.overrides_from))
    return rset


# --------------------------------------------------------------------------- overrides
def get_value(cfg: Config, dotted: str) -> Any:
    node: Any = cfg
    for part in dotted.split("."):
        if not hasattr(node, part):
            raise BipedError(f"no config key {dotted!r}")
        node = getattr(node, part)
    return node


def _relative(cfg: Config, key: str, spec: dict, where: str) -> float:
    ops = set(spec) - {"of"}
    if ops not in ({"add"}, {"times"}) or set(spec) - {"add", "times", "of"}:
        raise BipedError(f"{where}: {key}: a relative value is {{add: X}} or {{times: X}} (with of: KEY), "
                         f"not {spec}")
    ref = get_value(cfg, str(spec.get("of", key)))
    x = spec.get("add", spec.get("times"))
    if isinstance(ref, bool) or not isinstance(ref, (int, float)) or isinstance(x, bool) \
            or not isinstance(x, (int, float)):
        raise BipedError(f"{where}: {key}: a relative value needs numbers (the config's value is {ref!r})")
    v = ref + x if "add" in spec else ref * x
    return float(f"{v:.12g}")


def resolve(cond: Condition, cfg: Config, where: str = "") -> dict[str, Any]:
    """The condition's overrides as absolute dotted key -> value, relative ones taken on ``cfg`` (the config under
    test, its sets and duration applied); ``overrides_from`` first, the condition's own overrides over it."""
    where = where or f"condition {cond.name!r}"
    out: dict[str, Any] = {}
    if cond.overrides_from is not None:
        raw = read_yaml_file(Path(cond.overrides_from), "config file")
        if not isinstance(raw, dict):
            raise BipedError(f"{where}: {cond.overrides_from} is not a config (a mapping)")
        out.update(flatten(raw))
    for key, val in cond.overrides.items():
        out[key] = _relative(cfg, key, val, where) if isinstance(val, dict) else val
    return out


def condition_config(config: str | Path | None, sets: list[str], base: dict, values: dict, seed: int,
                     where: str) -> Config:
    """The config of one walk: ``config`` with ``sets``, then ``base`` (duration) and the condition's values."""
    try:
        return load_config(config, sets, {**base, **values, "seed": seed})
    except BipedError as exc:
        raise BipedError(f"{where}: {exc}") from None


# --------------------------------------------------------------------------- the verdict
def _within(name: str, got, want: float, tol: float, unit: str) -> str:
    if got is None or not math.isfinite(float(got)):
        return f"no {name}"
    off = abs(float(got) - want) / want
    return "" if off <= tol else f"{name} {float(got):.4g} {unit} is {100 * off:.1f} % from {want:g}"


def verdict(cond: Condition, summary: dict) -> dict:
    """One walk under ``cond``: walked (no fall), the fall's time, steps, period, omega, and passed with why not."""
    fell = bool(summary.get("fell"))
    row = {"walked": not fell, "fall_time_s": summary.get("fall_time_s") if fell else None,
           "steps": int(summary.get("n_steps") or 0), "step_period_s": summary.get("step_period_s"),
           "omega_end": summary.get("omega_final_rad_s")}
    why = []
    if fell:
        why.append(f"fell at {float(summary.get('fall_time_s') or 0):.2f} s"
                   + (f" ({summary['fall_reason']})" if summary.get("fall_reason") else ""))
    elif cond.passes == "crossed" and not summary.get("crossed_feature"):
        why.append(f"not over the {summary.get('terrain_kind') or 'feature'} when the walk ended")
    elif cond.passes == "stopped" and not summary.get("stopped"):
        sp = summary.get("final_speed_m_s")
        why.append("not at rest at the end" + (f" (speed {sp:.3f} m/s)" if sp is not None else ""))
    if not fell and cond.check is not None:
        c = cond.check
        if c.step_period_s is not None:
            why.append(_within("step period", row["step_period_s"], c.step_period_s, c.tolerance, "s"))
        if c.omega_rad_s is not None:
            why.append(_within("omega", row["omega_end"], c.omega_rad_s, c.tolerance, "rad/s"))
    why = [w for w in why if w]
    row.update({"check": "passed" if not why else "failed", "why": "; ".join(why)})
    return row


def summarise(rows: list[dict], skipped: list[dict]) -> dict:
    """Per condition: walked and passed n of N, the earliest fall; overall: the fractions and the worst condition
    (fewest passed, then the earliest fall)."""
    by: dict[str, list[dict]] = {}
    for r in rows:
        by.setdefault(r["condition"], []).append(r)
    conds = {}
    for name, rs in by.items():
        falls = [r["fall_time_s"] for r in rs if not r["walked"] and r["fall_time_s"] is not None]
        conds[name] = {"walked": sum(r["walked"] for r in rs), "passed": sum(r["check"] == "passed" for r in rs),
                       "of": len(rs), "earliest_fall_s": min(falls) if falls else None,
                       "failed_seeds": [r["seed"] for r in rs if r["check"] != "passed"]}
    n = len(rows)
    worst = min(conds, key=lambda k: (conds[k]["passed"] / conds[k]["of"],
                                      conds[k]["earliest_fall_s"] if conds[k]["earliest_fall_s"] is not None
                                      else math.inf)) if conds else None
    return {"conditions": conds, "walks": n,
            "fraction_walked": sum(r["walked"] for r in rows) / n if n else None,
            "fraction_passed": sum(r["check"] == "passed" for r in rows) / n if n else None,
            "worst_condition": worst if worst is not None and conds[worst]["passed"] < conds[worst]["of"] else None,
            "skipped": skipped}


def table_lines(summary: dict, rows: list[dict]) -> list[str]:
    """The per-condition table as text lines (what ``biped robustness`` prints): passed and walked n of N, the
    earliest fall and the first reason a seed failed."""
    conds = summary["conditions"]
    width = max([len(n) for n in conds] + [9])
    lines = [f"{'condition':<{width}}  passed  walked  earliest fall  first failure"]
    for name, c in conds.items():
        fall = f"{c['earliest_fall_s']:.2f} s" if c["earliest_fall_s"] is not None else "-"
        why = next((f"seed {r['seed']}: {r['why']}" for r in rows if r["condition"] == name and r["why"]), "")
        lines.append(f"{name:<{width}}  {c['passed']:>2}/{c['of']:<3}  {c['walked']:>2}/{c['of']:<3}  {fall:>13}  "
                     f"{why}")
    fw, fp = summary.get("fraction_walked"), summary.get("fraction_passed")
    lines.append(f"overall: {fp:.0%} passed, {fw:.0%} walked of {summary['walks']} walks; worst condition: "
                 f"{summary.get('worst_condition') or 'none (all passed)'}")
    for s in summary.get("skipped") or []:
        lines.append(f"skipped: {s['condition']}: {s['why']}")
    return lines
