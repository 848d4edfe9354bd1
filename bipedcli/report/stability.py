"""The report's Stability section, from finished floquet.json, prc.json and gsn.json."""

from __future__ import annotations

import html
import json
import math
from pathlib import Path

from bipedcli.experiments.stability.options import CONDITIONS
from bipedcli.infra.files import read_bytes, read_text
from bipedcli.report.data import ANALYSIS_FILES, DAMAGED, Figure, ReportData, Section


# =========================================================================== the report's section
def find_result(root: Path, name: str) -> Path | None:
    root = Path(root)
    for p in [root / name] + sorted(root.glob(f"*/{name}")) + sorted(root.glob(f"*/*/{name}")):
        if p.is_file():
            return p
    return None


def _label(condition: str) -> str:
    return "with phase resetting" if condition == "phase_reset" else "without phase resetting"


def _floquet_sentence(conditions: dict) -> str:
    """One sentence per condition, from the numbers: stable or not, and what the slowest mode is."""
    out = []
    for name, c in conditions.items():
        m = c.get("max_abs")
        if m is None:
            why = c.get("error")
            out.append(f"{_label(name).capitalize()} no multipliers: {why}." if why and c.get("walking") else
                       f"{_label(name).capitalize()} there is no periodic gait to analyse.")
            continue
        lead = (c.get("eigenvectors") or [{}])[0].get("dominant") or [{}]
        verdict = "asymptotically stable" if m < 1 else "unstable"
        out.append(f"{_label(name).capitalize()} the gait is {verdict} (max |lambda| = {m:.3g}: a deviation "
                   f"shrinks to {m:.2f} of itself per stride in its slowest mode, dominated by "
                   f"{lead[0].get('name', 'n/a')}).")
    return " ".join(out)


def _prc_sentence(conditions: dict) -> str:
    parts = []
    for name, c in conditions.items():
        f = (c.get("forward") or {}).get("mean_phase_shift_rad")
        b = (c.get("backward") or {}).get("mean_phase_shift_rad")
        if f is None or b is None:
            continue
        if max(abs(f), abs(b)) < 1e-6:
            parts.append(f"{_label(name).capitalize()} a small push leaves no lasting phase shift: the CPG runs as "
                         "a clock and the robot locks back onto it.")
        else:
            parts.append(f"{_label(name).capitalize()} a small push shifts the gait's phase for good, by {f:+.2f} "
                         f"rad (forward push) and {b:+.2f} rad (backward) on average over the push phase: the "
                         "CPG follows the robot.")
    return " ".join(parts)


def _gsn_sentence(g: dict) -> str:
    a, b = g.get("phase_reset"), g.get("no_phase_reset")
    if a is None or b is None or not b:
        return ""
    more = "more" if a > b else "less"
    return (f"Phase resetting makes step time and length {more} sensitive to small pushes (GSN {a:.3g} against "
            f"{b:.3g}, a factor {a / b:.2f}), while it tolerates larger ones (see the push test).")


def _esc(x) -> str:
    return html.escape(str(x))


def _num(x, nd=3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{nd}g}"


def _walk_check_html(conditions: dict) -> str:
    """The dominant multiplier against the decay of a push in the plain walk, flagged where they disagree."""
    c = conditions.get("phase_reset") or {}
    decay, agree = c.get("walk_decay") or {}, c.get("walk_agreement") or {}
    rate = decay.get("decay_per_stride")
    if rate is None:
        why = decay.get("why")
        return f"<p>Check against the walk: {_esc(why)}.</p>" if why else ""
    pred = (c.get("walk_decay_predicted") or {}).get("decay_per_stride")
    starts = (f"the mean of {decay['starts']} walks along the gait, +- {_num(decay.get('decay_se'))}, "
              if decay.get("starts") else "")
    text = (f"Check against the walk: after a {_num(decay.get('push_n'))} N push, omega_ref's deviation in the plain "
            f"walk shrinks by {_num(rate)} per stride ({starts}fitted over {decay.get('fitted_strides')} strides), ")
    cw = agree.get("compared_with", "")
    if pred is not None and cw.startswith(("the stride map", "the Jacobian")):
        src = "the stride map's own strides predict" if cw.startswith("the stride map") else "the stride map's Jacobian predicts"
        text += (f"{src} {_num(pred)} for the same push and fit (the dominant multiplier is {_num(c.get('max_abs'))}: "
                 f"the rate over a finite window is |lambda| only for one real, well separated multiplier): a "
                 f"difference of {_num(agree.get('difference'))}")
    else:
        text += f"the dominant multiplier is {_num(c.get('max_abs'))}: a difference of {_num(agree.get('difference'))}"
    if agree.get("linear") is False:
        jd = (c.get("walk_decay_predicted") or {}).get("jacobian_decay_per_stride")
        text += (f" (J^k predicts {_num(jd)}: the multipliers are the map's slope within about one time step of "
                 "touchdown timing and do not describe a push the walk can measure)")
    if agree.get("agrees") is not False and agree.get("linear") is False:
        return (f"<p class='missing'>{_esc(text)}, within {_num(agree.get('tolerance'))}: the stride map describes the "
                "walk, its multipliers do not; read them as the 1 ms grid's.</p>")
    if agree.get("agrees") is False:
        return (f"<p class='missing'>{_esc(text)}, more than {_num(agree.get('tolerance'))}: the stride map does not "
                "describe the walk's slowest mode here; read the multipliers with care.</p>")
    return f"<p>{_esc(text)}, within {_num(agree.get('tolerance'))}.</p>"


def _floquet_html(fq_path: Path, parts: list, figs: dict) -> None:
    r = json.loads(read_text(fq_path))
    rows = []
    for name, c in r.get("conditions", {}).items():
        lead = (c.get("eigenvectors") or [{}])[0]
        dom = ", ".join(f"{d['name']} {d['weight']:.2f}" for d in lead.get("dominant", []))
        exc = ", ".join(f"{d['name']} {d['weight']:.2f}" for d in lead.get("excited_by", []))
        g = c.get("gait", {})
        rows.append(f"<tr><td>{_esc(name.replace('_', ' '))}</td><td>{_num(c.get('max_abs'), 4)}</td>"
                    f"<td>{_num(c.get('max_abs_eps2'), 4)}</td><td>{_num(c.get('selfcheck_rel_error'), 2)}</td>"
                    f"<td>{_esc(dom)}</td><td>{_esc(exc)}</td><td>{_num(g.get('step_period_s'), 4)}</td>"
                    f"<td>{_num(g.get('speed_m_s'), 3)}</td></tr>")
    parts.append(f"<h3>Floquet multipliers</h3><p>Return map: {_esc(r.get('section', ''))}. Central differences "
                 f"with eps = {_num(r.get('eps'))} and eps2 = {_num(r.get('eps2'))} (relative); self-check: "
                 f"{_esc(r.get('selfcheck_meaning', ''))}.</p><table><tr><th>condition</th><th>max |lambda|</th>"
                 "<th>max |lambda|, eps2</th><th>self-check error</th><th>slowest mode: shape</th>"
                 "<th>excited by</th><th>step period (s)</th><th>speed (m/s)</th></tr>" + "".join(rows)
                 + "</table>")
    parts.append(f"<p>{_esc(_floquet_sentence(r.get('conditions', {})))}</p>")
    parts.append(_walk_check_html(r.get("conditions", {})))
    png = fq_path.with_name("floquet.png")
    if png.is_file():
        figs["stability_floquet.png"] = read_bytes(png)
        parts.append('<img src="stability_floquet.png" alt="Floquet multipliers">')


def _prc_html(prc_path: Path, parts: list, figs: dict) -> None:
    r = json.loads(read_text(prc_path))
    rows = []
    for name, c in r.get("conditions", {}).items():
        f, b = c.get("forward", {}), c.get("backward", {})
        rows.append(f"<tr><td>{_esc(name.replace('_', ' '))}</td><td>{_num(f.get('mean_phase_shift_rad'))}</td>"
                    f"<td>{_num(b.get('mean_phase_shift_rad'))}</td><td>{_num(c.get('max_abs_phase_shift_rad'))}</td>"
                    f"<td>{_num(c.get('max_abs_phase_shift_next_rad'))}</td>"
                    f"<td>{_num(c.get('linearity_rel_error'), 2)}</td></tr>")
    parts.append(f"<h3>Phase response curve</h3><p>A push of {_num(r.get('force_n'))} N for "
                 f"{_num(r.get('duration_s'))} s ({_esc(r.get('force_source', ''))}) at each reference phase; "
                 f"{_esc(r.get('phase_shift_meaning', ''))}. Linearity: {_esc(r.get('linearity_meaning', ''))}.</p>"
                 "<table><tr><th>condition</th><th>mean shift, forward</th><th>mean shift, backward</th>"
                 "<th>max |shift|</th><th>max |shift| next stride</th><th>linearity error</th></tr>"
                 + "".join(rows) + "</table>")
    parts.append(f"<p>{_esc(_prc_sentence(r.get('conditions', {})))}</p>")
    png = prc_path.with_name("prc.png")
    if png.is_file():
        figs["stability_prc.png"] = read_bytes(png)
        parts.append('<img src="stability_prc.png" alt="phase response curve">')


def _gsn_html(g: dict, parts: list) -> None:
    parts.append(f"<h3>Gait sensitivity norm</h3><p>{_esc(g.get('definition', ''))}; units "
                 f"{_esc(g.get('units', ''))}.</p><table><tr><th>condition</th><th>GSN (RMS)</th><th>max</th>"
                 "<th>at phase (rad)</th></tr>" + "".join(
                     f"<tr><td>{_esc(k.replace('_', ' '))}</td><td>{_num(g.get(k))}</td>"
                     f"<td>{_num(g.get('detail', {}).get(k, {}).get('max'))}</td>"
                     f"<td>{_num(g.get('detail', {}).get(k, {}).get('max_at_phase_rad'))}</td></tr>"
                     for k in CONDITIONS if k in g) + "</table>")
    parts.append(f"<p>{_esc(_gsn_sentence(g))}</p>")


def _part(results_dir: Path, path: Path, draw, skipped: list | None, missing: list) -> bool:
    """Draw one analysis' part; a damaged file is skipped with its reason (the report lists it), not a traceback."""
    try:
        draw()
        return True
    except DAMAGED as exc:
        rel = path.parent.relative_to(results_dir).as_posix() if path.is_relative_to(results_dir) else str(path.parent)
        why = f"{path.name} unreadable ({type(exc).__name__}: {str(exc)[:80]})"
        if skipped is not None:
            skipped.append((rel or ".", why))
        missing.append(why)
        return False


def stability_html(results_dir: Path, skipped: list | None = None) -> tuple[str, dict[str, bytes]]:
    """The report's "Stability" section from finished analyses under ``results_dir`` (floquet.json,
    prc.json + prc.parquet, gsn.json, in it or a subfolder up to two levels down): (HTML, figures by
    file name). The HTML places the figures with ``<img src="NAME">``; no simulation is run. A damaged
    file is named in ``skipped`` (folder, reason) and left out."""
    parts = ["<p>What the paper leaves to future work, numerically: the Floquet multipliers of the stride map "
             "(the gait is asymptotically stable when every |lambda| &lt; 1), the phase response curve of the "
             "closed loop and the gait sensitivity norm, each with and without phase resetting "
             "(<code>biped analyze floquet | prc | gsn</code>).</p>"]
    figs: dict[str, bytes] = {}
    missing = []
    fq_path = find_result(results_dir, "floquet.json")
    if fq_path is not None:
        _part(results_dir, fq_path, lambda: _floquet_html(fq_path, parts, figs), skipped, missing)
    else:
        missing.append("floquet.json (biped analyze floquet)")
    prc_path = find_result(results_dir, "prc.json")
    if prc_path is not None:
        _part(results_dir, prc_path, lambda: _prc_html(prc_path, parts, figs), skipped, missing)
    else:
        missing.append("prc.json (biped analyze prc)")
    gsn_path = find_result(results_dir, "gsn.json") or prc_path
    if gsn_path is None:
        missing.append("gsn.json (biped analyze gsn)")
    else:
        def gsn() -> None:
            g = json.loads(read_text(gsn_path))
            g = g if gsn_path.name == "gsn.json" else g.get("gsn")
            if g is None:
                missing.append("gsn.json (biped analyze gsn)")
            else:
                _gsn_html(g, parts)
        _part(results_dir, gsn_path, gsn, skipped, missing)
    if missing:
        parts.append(f"<p class='missing'>missing: {_esc('; '.join(missing))}</p>")
    return "\n".join(parts), figs


def stability_section(data: ReportData) -> Section | None:
    """Floquet multipliers, PRC and GSN (``biped analyze``), where any of them is under the results folder."""
    if not any(find_result(data.root, name) for name in ANALYSIS_FILES):
        return None
    text, pngs = stability_html(data.root, data.results.skipped)
    return Section("Stability (the paper's future work)", text,
                   figures=[Figure(name, name, lambda png=png: png) for name, png in pngs.items()])
