"""A study's design: the study file (YAML, strict; see runs.study), its points (one config each) and its fingerprint."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
import yaml
from pydantic import Field, ValidationError, model_validator

from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import Config, bundled_config, flatten, format_validation_error, load_config, parse_override, read_yaml_file, safe_yaml
from bipedcli.settings.base import Float, Int, _Strict
from bipedcli.settings.limits import SafeName, check_study_size

STUDY_VERSION = 1
STAGES = ("walk", "sweep", "floquet", "prc")  # floquet, prc: the stability analyses (biped analyze), per point
TABLE_FILES = ("study.parquet", "study.png", "summary.json")


# --------------------------------------------------------------------------- the study file
class GridDesign(_Strict):
    kind: Literal["grid"]
    keys: dict[str, list[Any]] = Field(description="config key -> values; every combination is a point")


class OneAtATimeDesign(_Strict):
    kind: Literal["one_at_a_time"]
    keys: dict[str, list[Any]] = Field(description="config key -> values, each tried with the other keys at the base")


class RandomDesign(_Strict):
    kind: Literal["random"]
    bounds: dict[str, tuple[Float, Float]] = Field(description="config key -> [low, high], uniform")
    n: Int = Field(ge=1, le=10000)
    seed: Int = Field(0, ge=0)
    log: list[str] = Field([], description="keys drawn log-uniformly (bounds > 0)")
    integer: list[str] = Field([], description="keys rounded to integers")

    @model_validator(mode="after")
    def _check(self) -> "RandomDesign":
        for k, (lo, hi) in self.bounds.items():
            if not lo <= hi:
                raise ValueError(f"design.bounds.{k}: low must not exceed high")
            if k in self.log and lo <= 0:
                raise ValueError(f"design.bounds.{k}: a log-uniform key needs bounds > 0")
        for k in self.log + self.integer:
            if k not in self.bounds:
                raise ValueError(f"design: {k} has no bounds")
        return self


Design = Annotated[Union[GridDesign, OneAtATimeDesign, RandomDesign], Field(discriminator="kind")]


class StudyFile(_Strict):
    name: SafeName | None = None
    description: str = ""
    config: str | None = None
    base: dict[str, Any] = {}
    stages: list[Literal["walk", "sweep", "floquet", "prc"]] = ["walk", "sweep"]
    design: Design | None = None
    seeds: Int | list[Int] | None = None
    walk_files: Literal["all", "summary"] = Field("all", description="what each walk keeps: all (timeseries, "
                                                  "steps, walk.rrd, filmstrip, figure) or summary (summary.json, "
                                                  "config.yaml, steps.parquet: for studies of many walks, several "
                                                  "times faster)")

    @model_validator(mode="after")
    def _check(self) -> "StudyFile":
        if not self.stages or len(set(self.stages)) != len(self.stages):
            raise ValueError("stages must list walk, sweep, floquet and/or prc, each once")
        keys = design_keys(self)
        for k in keys:
            if k == "seed":
                raise ValueError("vary the seed with 'seeds', not as a design key")
        if self.design is not None and not keys:
            raise ValueError("design has no keys")
        if self.design is not None and not isinstance(self.design, RandomDesign):
            for k, v in self.design.keys.items():
                if not v:
                    raise ValueError(f"design.keys.{k} has no values")
        if isinstance(self.seeds, int) and not 1 <= self.seeds <= 10000:
            raise ValueError("seeds: a count from 1 to 10000 (or a list of seeds)")
        if isinstance(self.seeds, list) and (not self.seeds or min(self.seeds) < 0):
            raise ValueError("seeds: a non-empty list of seeds >= 0")
        check_study_size(self.design, self.seeds)
        return self


def design_keys(study: StudyFile) -> list[str]:
    d = study.design
    if d is None:
        return []
    return list(d.bounds) if isinstance(d, RandomDesign) else list(d.keys)


def load_named_file(path: Path, model, what: str, shape: str):
    """A study or calibration file: YAML (no aliases) validated by ``model``, one-line errors; its ``name``
    defaults to the file's stem and a relative ``config`` is taken from the file's folder. A bundled file is
    found by name from any folder (``studies/terrain.yaml``, ``calibrate.yaml``: ``config.bundled_config``)."""
    path = bundled_config(path)
    raw = read_yaml_file(Path(path), what)
    if not isinstance(raw, dict):
        raise BipedError(f"{what} {path} must hold a mapping{shape}")
    if raw.get("name") is None:  # the file's stem, validated like a name of its own
        raw["name"] = Path(path).stem
    if isinstance(raw.get("config"), str) and not Path(raw["config"]).is_absolute():  # validated as given here
        raw["config"] = str((Path(path).parent / raw["config"]).resolve())
    try:
        obj = model.model_validate(raw)
    except ValidationError as err:
        raise BipedError(f"{what} {path}: " + format_validation_error(err).replace("config key", "key")) from None
    return obj


def load_study(path: Path) -> StudyFile:
    return load_named_file(path, StudyFile, "study file", " (base, stages, design, seeds)")


def split_values(raw: str) -> list[Any]:
    """``"a,b,c"`` -> three YAML values; a YAML list or mapping (``[x, y]``) is one value."""


    text = raw.strip()
    if text.startswith(("[", "{")):
        parts = [text]
    else:
        parts = [p for p in text.split(",")]
    out = []
    for p in parts:
        try:
            out.append(safe_yaml(p) if p.strip() else None)
        except yaml.YAMLError:
            out.append(p)
    return out


def study_from_options(sets: list[str], stages: str | None, seeds: int | None, config: Path | None) -> StudyFile:
    """The shorthand ``--stages walk,sweep --set KEY=a,b,c --set KEY2=x --seeds N``: comma lists make a grid."""

    base: dict[str, Any] = {}
    grid: dict[str, list[Any]] = {}
    for item in sets:
        key, _ = parse_override(item)
        vals = split_values(item.split("=", 1)[1])
        if len(vals) == 1:
            base[key] = vals[0]
        else:
            grid[key] = vals
    st = [s.strip() for s in (stages or "walk,sweep").split(",") if s.strip()]
    bad = [s for s in st if s not in STAGES]
    if bad:
        raise BipedError(f"--stages: unknown stage {bad[0]!r} ({', '.join(STAGES)})")
    try:
        return StudyFile(name="study", config=str(config) if config else None, base=base, stages=st,
                         design=GridDesign(kind="grid", keys=grid) if grid else None, seeds=seeds)
    except ValidationError as err:
        raise BipedError(format_validation_error(err).replace("config key", "study key")) from None


# --------------------------------------------------------------------------- points
@dataclass
class Point:
    index: int
    values: dict[str, Any]  # the design's keys set at this point
    seed: int
    varied: str  # one_at_a_time: the key varied here ("base" for the base point); else ""
    cfg: Config | None = None
    learn_fp: str = ""
    walk_fp: str = ""
    sweep_fp: str = ""


def _design_points(study: StudyFile) -> list[tuple[dict, str]]:
    d = study.design
    if d is None:
        return [({}, "")]
    if isinstance(d, GridDesign):
        keys = list(d.keys)
        return [(dict(zip(keys, combo)), "") for combo in itertools.product(*(d.keys[k] for k in keys))]
    if isinstance(d, OneAtATimeDesign):
        pts = [({}, "base")]
        for k, vals in d.keys.items():
            pts += [({k: v}, k) for v in vals]
        return pts

    rng = np.random.default_rng(d.seed)
    pts = []
    for _ in range(d.n):
        vals = {}
        for k, (lo, hi) in d.bounds.items():
            u = rng.random()
            v = math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))) if k in d.log else lo + u * (hi - lo)
            vals[k] = int(round(v)) if k in d.integer else float(f"{v:.6g}")
        pts.append((vals, ""))
    return pts


def seeds_of(study: StudyFile, base_seed: int) -> list[int]:
    if study.seeds is None:
        return [base_seed]
    if isinstance(study.seeds, int):
        return list(range(1, study.seeds + 1))
    return list(study.seeds)


def get_key(cfg: Config, dotted: str) -> Any:
    node: Any = cfg
    for part in dotted.split("."):
        node = getattr(node, part)
    return node


def point_config(study: StudyFile, values: dict, seed: int | None, where: str) -> Config:
    v = flatten(dict(study.base))
    v.update(flatten(values))
    if seed is not None:
        v["seed"] = seed
    try:
        return load_config(study.config, [], v)
    except BipedError as exc:
        raise BipedError(f"{where}: {exc}") from None


def make_points(study: StudyFile) -> list[Point]:
    base = point_config(study, {}, None, "study base")
    pts = []
    for values, varied in _design_points(study):
        for seed in seeds_of(study, base.seed):
            p = Point(len(pts), values, seed, varied)
            shown = ", ".join(f"{k}={v}" for k, v in values.items()) or "the base"
            p.cfg = point_config(study, values, seed, f"study point {p.index} ({shown}, seed {seed})")
            pts.append(p)
    return pts


def _hash(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:16]


def study_fingerprint(study: StudyFile, points: list[Point]) -> str:
    """What the study's results depend on: its stages and every point's resolved config."""
    return _hash([STUDY_VERSION, sorted(study.stages), [[p.values, p.seed, p.varied, p.cfg.model_dump(mode="json")]
                                                        for p in points]])
