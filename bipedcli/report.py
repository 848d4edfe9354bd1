"""`biped report`: the paper's Section 5 beside ours, from finished outputs only (no simulation).

A results folder holds stage folders, found by what they contain:
a learn folder (weights.json + summary.json), walk folders (steps.parquet +
summary.json with n_steps; one per adaptation gain K for Fig. 5) and a sweep folder
(sweep.parquet). ``biped reproduce`` lays them out as learn/, walk_K0.2/,
walk_K0.5/, walk_K0.8/ and sweep/. The paper's numbers come from ``bipedcli.paper``,
the assumptions from the config fields' metadata (``bipedcli.assumptions``).

How a report is made: ``build(root)`` is ``discover`` -> ``collect`` -> ``figures`` -> ``render``.

- ``discover(root)`` reads every stage folder once (``Results``; a damaged one is skipped
  with its reason, and the report is partial).
- ``collect(results)`` gives a ``ReportData``: the stages used (``Stage``: summary, config,
  provenance), the assumptions table, and one ``Section`` per function of ``SECTIONS``.
- ``figures(data)`` draws every section's figures (PNG bytes by file name; the drawing is
  in ``bipedcli.plots``).
- ``render(data, figs)`` writes the page: the paper-vs-ours table (every section's
  ``PaperRow``s, in order), then each section: its title, text, tables and figures.
  ``ReportData.to_json`` is report.json.

To add a section (e.g. "What the silent assumptions do", "Stability", "Terrain (Section 6)"):

1. write ``def stability_section(data: ReportData) -> Section`` returning its title,
   ``paper_rows`` (rows of the paper-vs-ours table), ``text`` (HTML, escape with ``_text``/
   ``_fmt``), ``tables`` (``Table(id, rows)``: rows are a dataclass whose fields carry
   ``col(header, digits)``; report.json gets them under "tables") and ``figures``
   (``Figure(file name, alt text, a function in plots.py that returns PNG bytes)``), or
   ``Section(title, missing="no stability results (run ...)")`` without its inputs, or None to
   leave the page without it (an optional section); the text may place a figure itself with
   ``<img src="FILE NAME">`` (embedded there, not again below);
2. put it into ``SECTIONS`` where it belongs on the page, and its figure file names into
   ``REPORT_FILES`` (``figures`` refuses names not listed: the report stage removes the
   listed files of an older report);
3. if it reads a new kind of stage folder, either find its folders under ``data.root`` itself
   (as ``study.report_section`` does) or teach ``_load`` to recognise it (a new kind) and
   ``discover`` where to file it in ``Results``; ``Results.missing`` lists only the stages
   without which the report is partial.
"""

from __future__ import annotations

import base64
import hashlib
import html
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from . import __version__, assumptions, paper
from .assumptions import AssumptionRow
from .config import safe_yaml
from .errors import BipedError

REPORT_FILES = ["report.html", "report.json", "fig_demo.png", "fig2.png", "fig3.png", "fig4.png", "fig5.png",
                "push.png", "stability_floquet.png", "stability_prc.png"]
ANALYSIS_FILES = ("floquet.json", "prc.json", "gsn.json")
#: figures named after the study, calibration or terrain study they show (``study.report_section``,
#: ``terrain_study.report_section``)
STUDY_FIGURE_PREFIXES = ("study_", "assumptions_", "calibration_", "terrain_")


def is_report_file(name: str) -> bool:
    """A file a report writes: a fixed one, or a study's or calibration's figure."""
    return name in REPORT_FILES or (name.endswith(".png") and name.startswith(STUDY_FIGURE_PREFIXES))
STAGE_MARKERS = ("weights.json", "summary.json", "steps.parquet", "timeseries.parquet", "sweep.parquet")
STUDY_MARKERS = ("study.json", "calibration.parquet")
MAIN_GAIN = paper.ADAPTATION_GAINS[1]  # the walk of Fig. 2-4 (the paper shows one run; ours: K = 0.5)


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
        s = json.loads((folder / "summary.json").read_text())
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
        df = pd.read_parquet(folder / name)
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
        raw = (folder / name).read_bytes()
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
            json.loads((d / "weights.json").read_text())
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


# --------------------------------------------------------------------------- formatting
def _text(x) -> str:
    """Text content for HTML (quotes left as they are)."""
    return html.escape(str(x), quote=False)


def _data_uri(png: bytes) -> str:
    return f"data:image/png;base64,{base64.b64encode(png).decode()}"


def _img(png: bytes, alt: str) -> str:
    return f'<img alt="{html.escape(alt)}" src="{_data_uri(png)}">'


def _fmt(x, nd=3) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "n/a"
    return f"{x:.{nd}f}" if isinstance(x, (float, np.floating)) else html.escape(str(x))


def _ratio(ours, paper_value) -> str:
    if ours is None or paper_value in (None, 0):
        return "n/a"
    return f"{ours / paper_value:.2f}"


def _phases(phases) -> str:
    return ", ".join(f"{p:g}" for p in phases[:4]) if phases else "n/a"


def col(header: str, digits: int | None = None):
    """A table column: a dataclass field with its header and, for numbers, the digits shown."""
    return field(metadata={"th": header, "nd": digits})


# --------------------------------------------------------------------------- rows, tables, figures, sections
@dataclass
class PaperRow:
    quantity: str = col("quantity")
    paper: float | None = col("paper", 3)
    ours: float | None = col("ours", 3)
    ratio: str = col("ours / paper")
    note: str = col("note")

    @classmethod
    def vs(cls, quantity: str, paper_value: float, ours: float | None, note: str = "") -> "PaperRow":
        return cls(quantity, paper_value, ours, _ratio(ours, paper_value), note)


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

    def to_json(self) -> dict:
        """report.json."""
        return {"paper_vs_ours": [asdict(r) for r in self.paper_rows], "missing": self.results.missing,
                "skipped": [{"folder": n, "reason": w} for n, w in self.results.skipped],
                "assumptions": {r.key: r.to_json() for r in self.assumptions},
                "tables": {t.id: [asdict(r) for r in t.rows] for s in self.sections for t in s.tables}}


# --------------------------------------------------------------------------- collect
def _read_config(folder: Path) -> tuple[dict | None, str]:
    """A stage's config.yaml and its sha256 (12 hex digits), or (None, "n/a")."""
    try:
        raw = (folder / "config.yaml").read_bytes()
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


def collect(res: Results) -> ReportData:
    """Everything the report shows, read from the discovered results (no figures drawn yet)."""
    stages = _stages(res)
    data = ReportData(res.root, res, stages, assumptions.rows({st.name: _assumed(st) for st in stages}))
    data.sections = [s for s in (make(data) for make in SECTIONS) if s is not None]
    return data


# --------------------------------------------------------------------------- the sections
def demo_section(data: ReportData) -> Section:
    learn = data.of_kind("learn")
    if not learn:
        return Section("1. Demonstration", missing="no learn results.")
    st = learn[0]
    s = st.summary
    pe = s.get("period_estimates", {})
    nrmse = s.get("fit_nrmse", {})
    text = (f"<p>{_text(s.get('demo', {}).get('path'))} ({_fmt(s.get('n_cycles'), 1)} cycles). "
            f"Period {_fmt(s.get('period_s'), 4)} s: FFT {_fmt(pe.get('fft'), 4)} s, autocorrelation "
            f"{_fmt(pe.get('autocorrelation'), 4)} s, reported ({_text(pe.get('reported'))}) "
            f"{_fmt(s.get('period_s'), 4)} s; heel-strike reference {_fmt(s.get('reference_stride_s'), 4)} s "
            f"({_text(s.get('heel_strike_source'))}). DMP fit NRMSE hip {_fmt(nrmse.get('hip'), 4)}, knee "
            f"{_fmt(nrmse.get('knee'), 4)} ({s.get('n_kernels')} kernels, {_text(s.get('lwr_method'))} LWR).</p>")
    rows = [PaperRow.vs("demo gait period T (s)", paper.DEMO_PERIOD_S.value, s.get("period_s"),
                        "different subjects: the paper's 29-year-old male vs the bundled Moore et al. (2015) subject 7"),
            PaperRow.vs("demo frequency f (Hz)", paper.DEMO_FREQUENCY_HZ.value, s.get("frequency_hz"))]
    png = st.got["learn.png"]
    return Section("1. Demonstration, power spectrum and DMP fit", text, paper_rows=rows,
                   figures=[Figure("fig_demo.png", "demonstration, spectrum and fit", lambda: png)])


def _converging(summary: dict) -> str:
    """A warning where omega still moved by more than 0.5% over the last 20 steps."""
    d = summary.get("omega_change_last_steps")
    if d is None or abs(d) <= 0.005:
        return ""
    return f"; still converging: omega changed {100 * d:+.1f}% over the last 20 steps (run longer)"


def _annealed_k0(st: Stage) -> float | None:
    """K0 when this walk ran with the annealed gain K = K0 / n (the paper's hardware setting), else None."""
    cpg = (st.config or {}).get("cpg") or {}
    return cpg.get("anneal_k0") if cpg.get("anneal") else None


def _gain_label(st: Stage) -> str:
    k0 = _annealed_k0(st)
    return f"K = {k0:g}/n" if k0 is not None else f"K = {st.summary.get('adaptation_gain'):g}"


def _walk_paper_rows(s: dict) -> list[PaperRow]:
    k = s.get("adaptation_gain")
    period_note = "fell" if s.get("fell") else f"mean of the last 20 steps; cv {_fmt(s.get('step_period_cv'), 4)}"
    return [PaperRow.vs(f"stepping period, K = {k:g} (s)", paper.STEP_PERIOD_S.value, s.get("step_period_s"),
                        period_note),
            PaperRow.vs(f"CPG frequency omega, K = {k:g} (rad/s)", paper.OMEGA_RAD_S.value, s.get("omega_final_rad_s"),
                        f"pi/omega = {_fmt(s.get('pi_over_omega_s'), 4)} s" + _converging(s))]


def _walk_row(st: Stage) -> WalkRow:
    s = st.summary
    return WalkRow(st.name, s.get("adaptation_gain"), s.get("fell"), s.get("sim_time_s"), s.get("n_steps"),
                   s.get("step_period_s"), s.get("omega_final_rad_s"), s.get("mean_speed_m_s"))


def walk_section(data: ReportData) -> Section:
    from . import plots

    walks = data.of_kind("walk")
    if not walks:
        return Section("2. Walking", missing="no walk results (Fig. 2-5).")
    constant = [w for w in walks if _annealed_k0(w) is None]  # Section 5's runs; annealed ones are Section 6's
    main = next((w for w in constant if abs(w.summary.get("adaptation_gain", -1) - MAIN_GAIN) < 1e-9), walks[0])
    ts, steps, film = main.got["ts"], main.got["steps"], main.got["filmstrip.png"]
    runs = [(_gain_label(w), w.got["steps"]) for w in walks]
    figs = [Figure("fig2.png", "Fig. 2", lambda: plots.fig2(ts, steps, main.name)),
            Figure("fig3.png", "Fig. 3", lambda: plots.fig3(ts, steps)),
            Figure("fig4.png", "Fig. 4 filmstrip", lambda: film, heading="Fig. 4: one step at 15 fps"),
            Figure("fig5.png", "Fig. 5", lambda: plots.fig5(runs))]
    title = "2. Walking (Fig. 2-5)" if constant else "2. Walking with the hardware settings (Fig. 6-8 analogues)"
    return Section(title, tables=[Table("walks", [_walk_row(w) for w in walks])], figures=figs,
                   paper_rows=[r for w in constant for r in _walk_paper_rows(w.summary)])


def experiment_section(data: ReportData) -> Section | None:
    """Section 6: walks with the paper's hardware settings (annealed K = K0/n); absent without such a walk."""
    walks = [w for w in data.of_kind("walk") if _annealed_k0(w) is not None]
    if not walks:
        return None
    rows, notes = [], []
    for w in walks:
        s, k0 = w.summary, _annealed_k0(w)
        n = int(s.get("n_steps") or 0)
        rows.append(PaperRow.vs(f"stepping period, hardware settings, {w.name} (s)",
                                paper.EXPERIMENT_STEP_PERIOD_S.value, s.get("step_period_s"),
                                "fell" if s.get("fell") else f"mean of the last 20 of {n} steps"))
        if n > 1 and s.get("step_period_s"):
            gap_left = float(np.prod(1.0 - k0 / np.arange(1, n + 1)))  # eq 18 with K = K0/k at step k
            notes.append(
                f"<p>{_text(w.name)}: after {n} steps omega is {_fmt(s.get('omega_final_rad_s'))} rad/s, so pi/omega = "
                f"{_fmt(s.get('pi_over_omega_s'), 3)} s while the robot steps every {_fmt(s.get('step_period_s'), 3)} "
                f"s. With K = K0/n the gains add up only as K0 ln n = {k0 * np.log(n):.3f} (K0 = {k0:g}): eq 18 has "
                f"closed only {1 - gap_left:.0%} of the initial gap between omega and pi/T, so the stepping rhythm is "
                f"set by phase resetting and the mechanics, not by omega. The paper reports 'about {paper.EXPERIMENT_STEP_PERIOD_S.value:g} s' for the real robot.</p>")
    text = (f"<p>The paper's hardware settings (Section 6): omega0 = {paper.EXPERIMENT_OMEGA0_RAD_S:g} rad/s, "
            f"K = K0/n with K0 = {paper.EXPERIMENT_K0:g}, reset offset alpha = {paper.EXPERIMENT_RESET_OFFSET_RAD:g} rad "
            "(<code>configs/experiment.yaml</code>), on the simulated robot.</p>") + "".join(notes)
    return Section("Section 6: the hardware settings in simulation", text, paper_rows=rows)


RESET_PUSHES = ((paper.FWD_RESET_MAX_N, "forward", "max"), (paper.FWD_RESET_MIN_N, "forward", "min"),
                (paper.BWD_RESET_MAX_N, "backward", "max"), (paper.BWD_RESET_MIN_N, "backward", "min"))


def _sweep_value_at(df: pd.DataFrame, reset: bool, direction: str, phase: float) -> float | None:
    sel = df[(df["phase_reset"] == reset) & (df["direction"] == direction)]
    if not len(sel):
        return None
    i = int(np.argmin(np.abs(sel["phase_rad"].to_numpy() - phase)))
    return float(sel["max_force_n"].iloc[i])


def _sweep_paper_rows(summary: dict, df: pd.DataFrame) -> list[PaperRow]:
    r = summary.get("results", {})
    rows = []
    for number, direction, which in RESET_PUSHES:
        series = r.get(f"phase_reset.{direction}", {})
        rows.append(PaperRow.vs(f"push, {direction}, with reset: {which} (N)", number.value,
                                series.get(f"{which}_force_n"),
                                f"paper at phi = {_phases(number.at_phase_rad)}; ours at "
                                f"{_phases(series.get(f'{which}_at_phase_rad'))}"))
    no_reset = paper.FWD_NO_RESET_AT_1_1_N
    phase = no_reset.at_phase_rad[0]
    without = _sweep_value_at(df, False, "forward", phase)
    with_ = _sweep_value_at(df, True, "forward", phase)
    ours_max = r.get("no_phase_reset.forward", {})
    rows += [PaperRow.vs(f"push, forward, without reset, at phi = {phase:g} (N)", no_reset.value, without,
                         f"our maximum without reset: {_fmt(ours_max.get('max_force_n'), 1)} N at "
                         f"{_phases(ours_max.get('max_at_phase_rad'))}"),
             PaperRow(f"push, forward at phi = {phase:g}: with / without reset",
                      round(paper.FWD_RESET_MAX_N.value / no_reset.value, 2),
                      with_ / without if with_ and without else None, "",
                      "the paper's headline: phase resetting roughly doubles the tolerated forward push")]
    return rows


def sweep_section(data: ReportData) -> Section:
    from .plots import sweep_figure

    sweep = data.of_kind("sweep")
    if not sweep:
        return Section("3. Push test", missing="no sweep results.")
    s, df = sweep[0].summary, sweep[0].got["df"]
    text = (f"<p>{_text(s.get('push'))}; {_text(s.get('search'))}. Survival: "
            f"{_text(s.get('survival_definition'))}. Unpushed, the robot keeps walking: "
            f"{_text(json.dumps(s.get('unpushed_survives')))}. {s.get('series')} series, "
            f"{s.get('trials_total')} pushes.</p>")
    return Section("3. Push test", text, paper_rows=_sweep_paper_rows(s, df),
                   figures=[Figure("push.png", "push tolerance", lambda: sweep_figure(df))])


def stability_section(data: ReportData) -> Section | None:
    """Floquet multipliers, PRC and GSN (``biped analyze``), where any of them is under the results folder."""
    from . import analyze

    if not any(analyze.find_result(data.root, name) for name in ANALYSIS_FILES):
        return None
    text, pngs = analyze.stability_section(data.root)
    return Section("Stability (the paper's future work)", text,
                   figures=[Figure(name, name, lambda png=png: png) for name, png in pngs.items()])


def terrain_section(data: ReportData) -> Section | None:
    """Terrain (Section 6): every terrain study under the results folder (``biped study
    configs/studies/terrain.yaml``), where there is one."""
    from . import terrain_study

    text, pngs, skipped = terrain_study.report_section(data.root)
    data.results.skipped.extend(skipped)
    if not text:
        return None
    intro = (f"<p>The paper walked the real robot over carpet, a {1000 * paper.CORK_SHEET_THICKNESS_M:g} mm cork sheet "
             f"and a seesaw-like metal plate ({1000 * paper.SEESAW_PLATE_THICKNESS_M:g} mm, centre "
             f"{1000 * paper.SEESAW_CENTRE_HEIGHT_M:g} mm high), with phase resetting. Here every surface, the seesaw, "
             "slopes and steps are walked "
             "in simulation from several seeds, with and without phase resetting; the surfaces' friction and "
             "softness are our estimates (<code>bipedcli/terrain.py</code>).</p>")
    return Section("Terrain (Section 6)", intro + text,
                   figures=[Figure(name, name, lambda png=png: png) for name, png in pngs.items()])


def studies_section(data: ReportData) -> Section | None:
    """What the silent assumptions do: every study and calibration under the results folder (``biped study``,
    ``biped calibrate``), where there is one."""
    from . import study

    text, pngs = study.report_section(data.root)
    if not text:
        return None
    text = text.replace("<h2>What the silent assumptions do</h2>", "", 1)
    return Section("What the silent assumptions do", text,
                   figures=[Figure(name, name, lambda png=png: png) for name, png in pngs.items()])


def assumptions_section(data: ReportData) -> Section:
    return Section("Assumptions where the paper is silent",
                   "<p>Each is a config key (<code>--set KEY=VALUE</code>); the texts are the config fields' "
                   "metadata (<code>bipedcli/config.py</code>).</p>",
                   tables=[Table("assumptions", data.assumptions, AssumptionRow)])


def _provenance(root: Path, st: Stage) -> ProvenanceRow:
    p = st.summary.get("provenance", {})
    return ProvenanceRow(st.name, str(st.folder.relative_to(root)), p.get("package_version"), p.get("git_commit"),
                         st.config_sha256, p.get("created_utc"))


def provenance_section(data: ReportData) -> Section:
    return Section("Provenance", tables=[Table("provenance", [_provenance(data.root, st) for st in data.stages],
                                               ProvenanceRow)])


#: the report's sections, in page order (see the module docstring to add one)
SECTIONS: list[Callable[[ReportData], Section | None]] = [demo_section, walk_section, sweep_section,
                                                    experiment_section, terrain_section, stability_section,
                                                    studies_section,
                                                    assumptions_section, provenance_section]


# --------------------------------------------------------------------------- figures
def figures(data: ReportData) -> dict[str, bytes]:
    """Every section's figures, drawn: PNG bytes by file name."""
    out = {}
    for section in data.sections:
        for fig in section.figures:
            if not is_report_file(fig.name):
                raise ValueError(f"report figure {fig.name} is not in REPORT_FILES")
            out[fig.name] = fig.make()
    return out


# --------------------------------------------------------------------------- render
STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 4px 8px; text-align: left; }
th { background: #f3f3f3; } img { max-width: 100%; display: block; margin: 1em 0; }
.missing { color: #a00; font-weight: bold; }
"""


def _cell(value, digits: int | None) -> str:
    return _fmt(value, digits) if digits is not None else html.escape(str(value))


def table_html(t: Table) -> str:
    cols = t.columns()
    head = "<tr>" + "".join(f"<th>{_text(c.metadata['th'])}</th>" for c in cols) + "</tr>"
    body = "".join("<tr>" + "".join(f"<td>{_cell(getattr(r, c.name), c.metadata.get('nd'))}</td>" for c in cols)
                   + "</tr>" for r in t.rows)
    return f'<table id="{t.id}">{head}\n{body}</table>\n'


def _figure_html(fig: Figure, figs: dict[str, bytes]) -> str:
    heading = f"<h3>{_text(fig.heading)}</h3>" if fig.heading else ""
    return heading + _img(figs[fig.name], fig.alt)


def section_html(s: Section, figs: dict[str, bytes]) -> str:
    """Title, text, tables, figures; a figure the text places itself (``<img src="NAME">``) is embedded there."""
    head = f"<h2>{_text(s.title)}</h2>\n"
    if s.missing:
        return head + f"<p class='missing'>missing: {_text(s.missing)}</p>\n"
    text, rest = s.text, []
    for f in s.figures:
        ref = f'src="{f.name}"'
        if ref in text:
            text = text.replace(ref, f'src="{_data_uri(figs[f.name])}"')
        else:
            rest.append(f)
    return head + text + "".join(table_html(t) for t in s.tables) + "".join(_figure_html(f, figs) for f in rest) + "\n"


def render(data: ReportData, figs: dict[str, bytes]) -> str:
    """The self-contained report.html (figures embedded)."""
    missing = data.results.missing
    banner = f"<p class='missing'>Partial report, missing: {_text('; '.join(missing))}</p>\n" if missing else ""
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>bipedcli report: Nakanishi et al. (2004) reproduced</title>
<style>{STYLE}</style></head><body>
<h1>Learning from demonstration and adaptation of biped locomotion: reproduction report</h1>
<p>Nakanishi, Morimoto, Endo, Cheng, Schaal, Kawato (2004), Robotics and Autonomous Systems 47, 79-91,
reproduced by bipedcli {__version__} from the results in <code>{_text(data.root)}</code>.</p>
{banner}<h2>The paper's Section 5 beside ours</h2>
{table_html(Table("paper-vs-ours", data.paper_rows, PaperRow))}{''.join(section_html(s, figs) for s in data.sections)}
</body></html>
"""


def build(root: Path) -> tuple[str, dict[str, bytes], dict]:
    """The report's HTML, its figures as PNG, and report.json's content."""
    data = collect(discover(root))
    figs = figures(data)
    return render(data, figs), figs, data.to_json()
