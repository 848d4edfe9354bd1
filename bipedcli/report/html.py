"""HTML of the report: escaping and number formats, tables, sections, the page's style. Every section's HTML goes through here."""

from __future__ import annotations

import base64
import html

import numpy as np

from bipedcli.graphics.plots import image_format


# --------------------------------------------------------------------------- formatting
def esc(x) -> str:
    """Text content for HTML (quotes left as they are)."""
    return html.escape(str(x), quote=False)


def data_uri(image: bytes) -> str:
    """A PNG or SVG image as a data: URI."""
    kind = "svg+xml" if image_format(image) == "svg" else "png"
    return f"data:image/{kind};base64,{base64.b64encode(image).decode()}"


def img(png: bytes, alt: str) -> str:
    return f'<img alt="{html.escape(alt)}" src="{data_uri(png)}">'


def fmt(x, nd=3) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "n/a"
    return f"{x:.{nd}f}" if isinstance(x, (float, np.floating)) else html.escape(str(x))


def phase_list(phases) -> str:
    return ", ".join(f"{p:g}" for p in phases[:4]) if phases else "n/a"


# --------------------------------------------------------------------------- render
STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 4px 8px; text-align: left; }
th { background: #f3f3f3; } img { max-width: 100%; display: block; margin: 1em 0; }
.missing { color: #a00; font-weight: bold; }
"""


def _cell(value, digits: int | None) -> str:
    return fmt(value, digits) if digits is not None else html.escape(str(value))


def table_html(t) -> str:
    """A ``report.data.Table`` as HTML: one column per field, headers and digits from its ``col`` metadata."""
    cols = t.columns()
    head = "<tr>" + "".join(f"<th>{esc(c.metadata['th'])}</th>" for c in cols) + "</tr>"
    body = "".join("<tr>" + "".join(f"<td>{_cell(getattr(r, c.name), c.metadata.get('nd'))}</td>" for c in cols)
                   + "</tr>" for r in t.rows)
    return f'<table id="{t.id}">{head}\n{body}</table>\n'


def _figure_html(fig, figs: dict[str, bytes]) -> str:
    heading = f"<h3>{esc(fig.heading)}</h3>" if fig.heading else ""
    return heading + img(figs[fig.name], fig.alt)


def section_html(s, figs: dict[str, bytes]) -> str:
    """Title, text, tables, figures; a figure the text places itself (``<img src="NAME">``) is embedded there."""
    head = f"<h2>{esc(s.title)}</h2>\n"
    if s.missing:
        return head + f"<p class='missing'>missing: {esc(s.missing)}</p>\n"
    text, rest = s.text, []
    for f in s.figures:
        ref = f'src="{f.name}"'
        if ref in text:
            text = text.replace(ref, f'src="{data_uri(figs[f.name])}"')
        else:
            rest.append(f)
    return head + text + "".join(table_html(t) for t in s.tables) + "".join(_figure_html(f, figs) for f in rest) + "\n"
