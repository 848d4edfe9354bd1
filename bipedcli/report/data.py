"""What a report reads and holds: the stage folders found under a results folder (damaged ones skipped with their reason), the rows, tables, figures and sections of the page."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import read_bytes, read_text, regular
from bipedcli.settings import assumptions, paper
from bipedcli.settings.assumptions import AssumptionRow
from bipedcli.settings.config import safe_yaml

REPORT_FILES = ["report.html", "report.json", "fig_demo.png", "fig2.png", "fig3.png", "fig4.png", "fig5.png",
                "push.png", "stability_floquet.png", "stability_prc.png", "variants.png", "stumble.png",
                "robustness.png"]
ANALYSIS_FILES = ("floquet.json", "prc.json", "gsn.json")
#: figures named after the study, calibration or terrain study they show (``report.studies``,
#: ``report.terrain``)
STUDY_FIGURE_PREFIXES = ("study_", "assumptions_", "calibration_", "terrain_", "stumble_")


def is_report_file(name: str) -> bool:
    """A file a report writes: a fixed one, or a study's or calibration's figure (as PNG, SVG or PDF)."""
    stem, _, ext = name.rpartition(".")
    if ext not in ("png", "svg", "pdf"):
        return name in REPORT_FILES
    return f"{stem}.png" in REPORT_FILES or name.startswith(STUDY_FIGURE_PREFIXES)
STAGE_MARKERS = ("weights.json", "summary.json", "steps.parquet", "timeseries.parquet", "sweep.parquet")
#: their own sections find them (a stumble sweep's folder also holds the series machinery's sweep.parquet while
#: it runs: never taken for the push sweep)
STUDY_MARKERS = ("study.json", "calibration.parquet", "variant.json", "stumble.parquet", "robustness.parquet")
MAIN_GAIN = paper.ADAPTATION_GAINS[1]  # the walk of Fig. 2-4 (the paper shows one run; ours: K = 0.5)

#: what a damaged or foreign results file raises while a section reads it (JSON of another shape, truncated)
DAMAGED = (OSError, ValueError, AttributeError, KeyError, TypeError, IndexError)


@dataclass
class Results:
    root: Path
    learn: Path | None = None
    walks: list[Path] = field(default_factory=list)
    sweep: Path | None = None
    skipped: list[tuple[str, str]] = field(default_factory=list)  # (folder, why it was left out)
    loaded: dict = field(default_factory=dict)  # folder -> what was read from it (summary, tables, images)

    @property
    def missing(self) -> list[str]:
        out = []
        if self.learn is None:
            out.append("learn (run `biped learn --out RESULTS/learn`)")
        if not self.walks:
            out.append("walk (run `biped walk --duration 60 --out RESULTS/walk_K0.5`)")
        if self.sweep is None:
            out.append("sweep (run `biped perturb sweep --out RESULTS/sweep`)")
        return out + [f"{name} skipped: {why}" for name, why in self.skipped]


class Skip(Exception):
    """A stage folder that cannot be used, with the one-line reason."""


def _summary(folder: Path) -> dict:
    try:
        s = json.loads(read_text(folder / "summary.json"))
    except FileNotFoundError:
        raise Skip("no summary.json (an unfinished or killed run)") from None
    except OSError as exc:
        raise Skip(f"summary.json cannot be read ({exc.strerror})") from None
    except ValueError as exc:
        raise Skip(f"summary.json is corrupt ({str(exc).splitlines()[0]})") from None
    if not isinstance(s, dict):
        raise Skip("summary.json is corrupt (not a JSON object)")
    return s


def _table(folder: Path, name: str, columns=()) -> pd.DataFrame:
    try:
        df = pd.read_parquet(regular(folder / name))
    except FileNotFoundError:
        raise Skip(f"no {name}") from None
    except Exception as exc:  # pyarrow's ArrowInvalid, OSError and the like: a truncated or damaged file
        why = (str(exc).splitlines() or [type(exc).__name__])[0][:160]
        raise Skip(f"{name} is truncated or corrupt ({type(exc).__name__}: {why})") from None
    lost = [c for c in columns if c not in df.columns]
    if lost:
        raise Skip(f"{name} lacks the columns {', '.join(lost)}")
    return df


def _png(folder: Path, name: str) -> bytes:
    try:
        raw = read_bytes(folder / name)
    except OSError:
        raise Skip(f"no {name}") from None
    if not raw.startswith(b"\x89PNG\r\n\x1a\n"):
        raise Skip(f"{name} is not a PNG image (truncated or corrupt)")
    return raw


def _load(d: Path):
    """(kind, what was read) for a stage folder, or raise Skip."""
    s = _summary(d)
    if (d / "weights.json").is_file() and "period_s" in s:
        try:
            json.loads(read_text(d / "weights.json"))
        except (OSError, ValueError):
            raise Skip("weights.json is truncated or corrupt") from None
        return "learn", {"summary": s, "learn.png": _png(d, "learn.png")}
    if (d / "steps.parquet").is_file() or (d / "timeseries.parquet").is_file() or "n_steps" in s:
        if "n_steps" not in s:
            raise Skip("summary.json is not a walk's (no n_steps)")
        return "walk", {"summary": s, "ts": _table(d, "timeseries.parquet", ("time_s",)),
                        "steps": _table(d, "steps.parquet", ("time_s",)), "filmstrip.png": _png(d, "filmstrip.png")}
    if (d / "sweep.parquet").is_file():
        return "sweep", {"summary": s, "df": _table(d, "sweep.parquet", ("phase_rad", "direction", "phase_reset",
                                                                          "max_force_n"))}
    raise Skip("summary.json of no known stage (not a learn, walk or sweep folder)")


def check_results(root: Path) -> Path:
    if not Path(root).is_dir():
        raise BipedError(f"results folder not found: {root} (run `biped reproduce --out {root}` first)")
    return Path(root)


#: where `biped report` looks without --results: what `biped reproduce` writes, then the results root
DEFAULT_RESULTS = (Path("results/reproduce"), Path("results"))


def has_stages(root: Path) -> bool:
    """Does ``root`` hold a stage folder (learn, walk, sweep) or a study of its own?"""
    root = Path(root)
    if not root.is_dir():
        return False
    return any(d.is_dir() and not d.name.startswith(".") and any((d / m).exists() for m in STAGE_MARKERS)
               for d in root.iterdir())


def default_results() -> Path:
    """The results folder of a bare `biped report`: results/reproduce (what `biped reproduce` wrote) if it has
    stages, else results; neither: one line saying what to pass."""
    for root in DEFAULT_RESULTS:
        if has_stages(root):
            return root
    raise BipedError("no finished results in results/reproduce or results: run `biped reproduce` first, or pass "
                     "--results FOLDER (the --out of biped reproduce)")


def discover(root: Path) -> Results:
    check_results(root)
    res = Results(root)
    for d in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")):
        if not any((d / m).exists() for m in STAGE_MARKERS):
            continue  # not a stage folder (the report's own, for one)
        if any((d / m).exists() for m in STUDY_MARKERS):
            continue  # a study or calibration: its own sections find it (studies_section, terrain_section)
        try:
            kind, got = _load(d)
        except Skip as why:
            res.skipped.append((d.name, str(why)))
            continue
        if kind == "learn" and res.learn is None:
            res.learn = d
        elif kind == "walk":
            res.walks.append(d)
        elif kind == "sweep" and res.sweep is None:
            res.sweep = d
        else:
            continue
        res.loaded[d] = got
    if res.learn is None and not res.walks and res.sweep is None and not any(
            next(root.rglob(m), None) for m in STUDY_MARKERS):  # studies alone make a report of their sections
        skipped = "; skipped " + "; ".join(f"{n}: {w}" for n, w in res.skipped) if res.skipped else ""
        raise BipedError(f"no finished results in {root}{skipped}: run `biped reproduce --out {root}` (or `biped "
                         f"learn`, `biped walk`, `biped perturb sweep` with --out {root}/<stage>) first")
    return res


# --------------------------------------------------------------------------- rows, tables, figures, sections
def ratio(ours, paper_value) -> str:
    if ours is None or paper_value in (None, 0):
        return "n/a"
    return f"{ours / paper_value:.2f}"


def col(header: str, digits: int | None = None):
    """A table column: a dataclass field with its header and, for numbers, the digits shown."""
    return field(metadata={"th": header, "nd": digits})


@dataclass
class PaperRow:
    quantity: str = col("quantity")
    paper: float | None = col("paper", 3)
    ours: float | None = col("ours", 3)
    ratio: str = col("ours / paper")
    note: str = col("note")

    @classmethod
    def vs(cls, quantity: str, paper_value: float, ours: float | None, note: str = "") -> "PaperRow":
        return cls(quantity, paper_value, ours, ratio(ours, paper_value), note)


@dataclass
class WalkRow:
    run: str = col("run")
    gain: float | None = col("K")
    fell: bool | None = col("fell")
    sim_time_s: float | None = col("sim s", 1)
    n_steps: int | None = col("steps")
    step_period_s: float | None = col("step period (s)", 4)
    omega_rad_s: float | None = col("omega (rad/s)", 3)
    speed_m_s: float | None = col("speed (m/s)", 3)


@dataclass
class ProvenanceRow:
    stage: str = col("stage")
    folder: str = col("folder")
    version: str | None = col("bipedcli")
    commit: str | None = col("git commit")
    config_sha256: str = col("config sha256")
    created_utc: str | None = col("run (UTC)")


@dataclass
class Table:
    id: str
    rows: list  # of one row dataclass (its fields' ``col`` metadata are the columns)
    row_type: type | None = None  # for the header of an empty table

    def columns(self):
        cls = self.row_type or (type(self.rows[0]) if self.rows else None)
        return [f for f in fields(cls) if "th" in f.metadata] if cls else []


@dataclass
class Figure:
    name: str  # file name in the report folder (listed in REPORT_FILES)
    alt: str
    make: Callable[[], bytes]  # draws it (plots.py)
    heading: str = ""  # an <h3> above it


@dataclass
class Section:
    title: str
    text: str = ""  # HTML
    tables: list[Table] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    paper_rows: list[PaperRow] = field(default_factory=list)
    missing: str | None = None  # the one line shown instead, without its inputs


@dataclass
class Stage:
    """A stage folder the report uses."""

    name: str  # learn, the walk's folder name, sweep
    kind: str  # learn, walk, sweep
    folder: Path
    got: dict  # what discover read from it
    config: dict | None  # its config.yaml, where readable
    config_sha256: str

    @property
    def summary(self) -> dict:
        return self.got["summary"]


@dataclass
class ReportData:
    root: Path
    results: Results
    stages: list[Stage]
    assumptions: list[AssumptionRow]
    sections: list[Section] = field(default_factory=list)

    def of_kind(self, kind: str) -> list[Stage]:
        return [s for s in self.stages if s.kind == kind]

    @property
    def paper_rows(self) -> list[PaperRow]:
        return [r for s in self.sections for r in s.paper_rows]

    @property
    def robots(self) -> list[tuple[str, str]]:
        """The robot models (file name, sha256) the stages' provenance names, each once, in stage order."""
        out = []
        for st in self.stages:
            got = st.got.get("summary") if isinstance(st.got, dict) else None
            inputs = ((got or {}).get("provenance") or {}).get("inputs") or {}
            if isinstance(inputs, dict) and inputs.get("robot_model"):
                name = Path(str(inputs["robot_model"])).name
                if inputs.get("robot_model_ref"):  # a model of an installed package: which one, which version
                    name = (f"{inputs['robot_model_ref']} ({inputs.get('robot_model_package')} "
                            f"{inputs.get('robot_model_package_version') or 'version unknown'})")
                robot = (name, str(inputs.get("robot_model_sha256") or "n/a"))
                if robot not in out:
                    out.append(robot)
        return out

    def to_json(self) -> dict:
        """report.json."""
        return {"paper_vs_ours": [asdict(r) for r in self.paper_rows], "missing": self.results.missing,
                "robots": [{"model": name, "sha256": sha} for name, sha in self.robots],
                "skipped": [{"folder": n, "reason": w} for n, w in self.results.skipped],
                "assumptions": {r.key: r.to_json() for r in self.assumptions},
                "tables": {t.id: [asdict(r) for r in t.rows] for s in self.sections for t in s.tables}}


# --------------------------------------------------------------------------- collect
def _read_config(folder: Path) -> tuple[dict | None, str]:
    """A stage's config.yaml and its sha256 (12 hex digits), or (None, "n/a")."""
    try:
        raw = read_bytes(folder / "config.yaml")
    except OSError:
        return None, "n/a"
    try:
        loaded = safe_yaml(raw.decode())
    except (ValueError, yaml.YAMLError):  # UnicodeDecodeError among them
        loaded = None  # the assumptions table then says less; the numbers come from the summaries
    return (loaded if isinstance(loaded, dict) else None), hashlib.sha256(raw).hexdigest()[:12]


def _stage(name: str, kind: str, folder: Path, res: Results) -> Stage:
    return Stage(name, kind, folder, res.loaded[folder], *_read_config(folder))


def _stages(res: Results) -> list[Stage]:
    """The stages used, in the report's order: learn, walks by K, sweep."""
    walks = sorted((_stage(w.name, "walk", w, res) for w in res.walks),
                   key=lambda st: (st.summary.get("adaptation_gain", 0), st.name))
    learn = [_stage("learn", "learn", res.learn, res)] if res.learn else []
    sweep = [_stage("sweep", "sweep", res.sweep, res)] if res.sweep else []
    return learn + walks + sweep


def _assumed(st: Stage) -> dict[str, Any]:
    """{key: value} of the assumption fields this stage ran with: from its config.yaml, else its summary."""
    if st.config is not None:
        return assumptions.values(st.config, assumptions.sections_of(st.kind))
    entries = st.summary.get("assumptions")
    if not isinstance(entries, dict):
        return {}
    return {k: e["value"] for k, e in entries.items() if isinstance(e, dict) and "value" in e}
