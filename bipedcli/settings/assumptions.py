"""Where the paper is silent: the assumptions, read from the config fields' metadata.

Each field of ``bipedcli.settings.schema`` whose value the paper gives carries
``json_schema_extra={"paper": "<where>", "paper_value": "<constant of bipedcli.settings.paper>"}``
(``paper_value`` where the paper gives a number); each field whose value is our choice
carries ``json_schema_extra={"assumption": "<one sentence: what the paper does not say>"}``.
From that one source come:

- ``summary(cfg, sections_of(stage))``: ``{dotted key: {"value": v, "assumption": text}}``
  for a run's summary.json (``walk_summary.assumptions`` is the walk's);
- ``rows(values_by_stage)``: the report's table (``AssumptionRow``: the value each stage used);
- ``markdown_table()``: the README's table of the defaults
  (``python -m bipedcli.settings.assumptions`` prints it).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any, Literal

from pydantic import BaseModel

from bipedcli.settings import paper
from bipedcli.settings.config import LEARN_SECTIONS, Config

Kind = Literal["assumption", "paper"]


@dataclass(frozen=True)
class Marked:
    """One config field marked as the paper's or ours."""

    key: str  # dotted, as ``--set`` takes it: "robot.boom.pitch_stiffness"
    kind: Kind
    text: str  # the assumption, or where the paper gives the value
    paper_value: str | None = None  # the constant of bipedcli.settings.paper that holds the paper's number

    @property
    def section(self) -> str:
        return self.key.split(".", 1)[0]

    def source(self) -> str:
        """Where the paper gives it, with the paper's number: "Sec. 5: the amplitude r0 of eq 2 = 0.7"."""
        if self.paper_value is None:
            return self.text
        return f"{self.text} = {show(getattr(paper, self.paper_value))}"


def _submodel(annotation: Any) -> type[BaseModel] | None:
    return annotation if isinstance(annotation, type) and issubclass(annotation, BaseModel) else None


def leaves(model: type[BaseModel] = Config, prefix: str = "") -> Iterator[tuple[str, Any]]:
    """(dotted key, FieldInfo) of every leaf field, in the model's order."""
    for name, info in model.model_fields.items():
        sub = _submodel(info.annotation)
        if sub is not None:
            yield from leaves(sub, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", info


def marked(kind: Kind | None = None) -> list[Marked]:
    """The marked fields (of one kind, or both), in the config's order."""
    out = []
    for key, info in leaves():
        extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
        for k in ("assumption", "paper"):
            if k in extra and kind in (None, k):
                out.append(Marked(key, k, str(extra[k]), extra.get("paper_value")))
    return out


def value_at(tree: dict, key: str) -> Any:
    """The value at a dotted key of a config as a dict; KeyError where it is absent."""
    node: Any = tree
    for part in key.split("."):
        if not isinstance(node, dict):
            raise KeyError(key)
        node = node[part]
    return node


def values(tree: dict, sections: Iterable[str] | None = None) -> dict[str, Any]:
    """{key: value} of the assumption fields present in ``tree`` (a config as a dict), optionally
    only those of ``sections``."""
    keep = None if sections is None else set(sections)
    out = {}
    for m in marked("assumption"):
        if keep is not None and m.section not in keep:
            continue
        try:
            out[m.key] = value_at(tree, m.key)
        except KeyError:
            continue
    return out


def sections_of(stage: str) -> list[str]:
    """The config sections a stage runs with: learn its own, a walk all but the sweep's and the stumble's, others
    all."""
    if stage == "learn":
        return list(LEARN_SECTIONS)
    return [s for s in Config.model_fields if stage != "walk" or s not in ("sweep", "stumble")]


def summary(cfg: Config, sections: Iterable[str] | None = None) -> dict[str, dict]:
    """For summary.json: ``{key: {"value": v, "assumption": text}}`` (of ``sections``, default all)."""
    texts = {m.key: m.text for m in marked("assumption")}
    return {k: {"value": v, "assumption": texts[k]} for k, v in values(cfg.model_dump(mode="json"), sections).items()}


def show(value: Any) -> str:
    """A config value as YAML spells it: null, true, 0.5, [a, b]."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(show(v) for v in value) + "]"
    return str(value)


@dataclass
class AssumptionRow:
    """One row of the report's assumptions table."""

    key: str = field(metadata={"th": "config key"})
    value: str = field(metadata={"th": "our choice (from the configs used)"})
    assumption: str = field(metadata={"th": "what the paper does not say"})
    by_stage: dict[str, Any] = field(default_factory=dict, metadata={"hidden": True})  # stage -> value

    @property
    def uniform(self) -> bool:
        return len({show(v) for v in self.by_stage.values()}) <= 1

    def to_json(self) -> dict:
        one = next(iter(self.by_stage.values())) if self.by_stage and self.uniform else None
        return {"value": one, "values": self.by_stage, "assumption": self.assumption}


def _value_text(by_stage: dict[str, Any]) -> str:
    """One value, or each value with the stages that used it."""
    groups: dict[str, list[str]] = {}
    for stage, v in by_stage.items():
        groups.setdefault(show(v), []).append(stage)
    if len(groups) == 1:
        return next(iter(groups))
    return "; ".join(f"{v} ({', '.join(stages)})" for v, stages in groups.items())


def rows(values_by_stage: dict[str, dict[str, Any]]) -> list[AssumptionRow]:
    """The assumption fields that some stage used (stage -> ``values(...)``), in the config's order."""
    out = []
    for m in marked("assumption"):
        by_stage = {stage: vals[m.key] for stage, vals in values_by_stage.items() if m.key in vals}
        if by_stage:
            out.append(AssumptionRow(m.key, _value_text(by_stage), m.text, by_stage))
    return out


README_HEADER = ("config key (our choice: the paper is silent)", "default", "what the paper does not say")


def markdown_table() -> str:
    """The README's table: every assumption field with its default (what sits between the README's
    ``<!-- assumptions:start -->`` and ``<!-- assumptions:end -->``)."""
    lines = ["| " + " | ".join(README_HEADER) + " |", "|" + " --- |" * len(README_HEADER)]
    for r in rows({"default": values(Config().model_dump(mode="json"))}):
        cells = (f"`{r.key}`", f"`{r.value}`", r.assumption.replace("|", "\\|"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # pragma: no cover
    print(markdown_table(), end="")
