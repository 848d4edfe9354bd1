"""The closing sections: the assumptions where the paper is silent, and where every number came from."""

from __future__ import annotations

import json
from pathlib import Path

from bipedcli.infra.files import read_text
from bipedcli.infra.outputs import sha256_file
from bipedcli.report.data import ProvenanceRow, ReportData, Section, Stage, Table
from bipedcli.settings.assumptions import AssumptionRow


def assumptions_section(data: ReportData) -> Section:
    return Section("Assumptions where the paper is silent",
                   "<p>Each is a config key (<code>--set KEY=VALUE</code>); the texts are the config fields' "
                   "metadata (<code>bipedcli/settings/schema.py</code>).</p>",
                   tables=[Table("assumptions", data.assumptions, AssumptionRow)])


def _provenance(root: Path, st: Stage) -> ProvenanceRow:
    p = st.summary.get("provenance", {})
    return ProvenanceRow(st.name, str(st.folder.relative_to(root)), p.get("package_version"), p.get("git_commit"),
                         st.config_sha256, p.get("created_utc"))


#: the analyses' folders, by the file each writes (their provenance is in that file)
ANALYSIS_RECORDS = {"floquet.json": "floquet", "prc.json": "prc", "gsn.json": "gsn"}


def _analysis_rows(root: Path) -> list[ProvenanceRow]:
    """The stability analyses under ``root`` (one or two levels down), each with its own provenance."""
    rows = []
    for name, stage in ANALYSIS_RECORDS.items():
        for path in sorted(list(root.glob(f"*/{name}")) + list(root.glob(f"*/*/{name}"))):
            try:
                rec = json.loads(read_text(path))
                prov = rec.get("provenance") or {} if isinstance(rec, dict) else {}
            except (OSError, ValueError):
                continue
            cfg = path.parent / "config.yaml"
            sha = sha256_file(cfg) if cfg.is_file() else None
            rows.append(ProvenanceRow(stage, str(path.parent.relative_to(root)), prov.get("package_version"),
                                      prov.get("git_commit"), sha[:12] if sha else "n/a", prov.get("created_utc")))
    return rows


def provenance_section(data: ReportData) -> Section:
    """Where every number came from: each stage folder used (learn, walks, sweep) and each analysis."""
    rows = [_provenance(data.root, st) for st in data.stages] + _analysis_rows(data.root)
    return Section("Provenance", tables=[Table("provenance", rows, ProvenanceRow)])


#: the report's sections, in page order (see the module docstring to add one)
