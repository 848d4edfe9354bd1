"""The closing sections: the assumptions where the paper is silent, and where every number came from."""

from __future__ import annotations

from pathlib import Path

from bipedcli.report.data import ProvenanceRow, ReportData, Section, Stage, Table
from bipedcli.settings.assumptions import AssumptionRow


def assumptions_section(data: ReportData) -> Section:
    return Section("Assumptions where the paper is silent",
                   "<p>Each is a config key (<code>--set KEY=VALUE</code>); the texts are the config fields' "
                   "metadata (<code>bipedcli/settings/config.py</code>).</p>",
                   tables=[Table("assumptions", data.assumptions, AssumptionRow)])


def _provenance(root: Path, st: Stage) -> ProvenanceRow:
    p = st.summary.get("provenance", {})
    return ProvenanceRow(st.name, str(st.folder.relative_to(root)), p.get("package_version"), p.get("git_commit"),
                         st.config_sha256, p.get("created_utc"))


def provenance_section(data: ReportData) -> Section:
    return Section("Provenance", tables=[Table("provenance", [_provenance(data.root, st) for st in data.stages],
                                               ProvenanceRow)])


#: the report's sections, in page order (see the module docstring to add one)
