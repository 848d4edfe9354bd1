"""Loading a configuration: YAML files (bundled or given, size-checked, no aliases), ``--set a.b=value``
overrides (the value parsed as YAML: ``--set dmp.n_kernels=40``), one-line errors with the nearest key
suggested, and a config written back as YAML. The schema: ``settings.schema``.
"""

from __future__ import annotations

import copy
import difflib
import functools
import os
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import check_input, read_text, shown
from bipedcli.infra.paths import CONFIGS, DEFAULT_CONFIG
from bipedcli.settings.schema import Config

# --------------------------------------------------------------------------- loading
MAX_MESSAGE = 300  # characters of one error line


class _NoAliasLoader(yaml.SafeLoader):
    """YAML without anchors/aliases: a few bytes of aliases can expand to gigabytes (a 'YAML bomb')."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.YAMLError(f"YAML aliases (*{event.anchor}) are not accepted in configs")
        return super().compose_node(parent, index)


@functools.lru_cache(maxsize=64)
def _parsed(text: str) -> Any:
    return yaml.load(text, Loader=_NoAliasLoader)  # noqa: S506 (a SafeLoader subclass)


def safe_yaml(text: str) -> Any:
    """``yaml.safe_load`` without aliases (raises yaml.YAMLError). The same text is parsed once (a study reads its
    base config once a point: the pure-Python parser takes about 50 ms for a bundled config); each call gets its own
    copy, so a caller may change what it gets."""
    return copy.deepcopy(_parsed(text))


def short(value: Any) -> str:
    """A value for an error line: numbers as %.4g, long text cut."""
    if isinstance(value, bool) or value is None:
        return repr(value)
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, int):
        return f"{value:.4g}" if abs(value) >= 10**6 else str(value)
    text = repr(value)
    if isinstance(value, str) and "\\udc" in text:  # the bytes of a file name that is not UTF-8: shown as \xNN
        text = "'" + shown(value) + "'"
    return text if len(text) <= 60 else text[:57] + "..."


def clip(message: str, limit: int = MAX_MESSAGE) -> str:
    """One line of at most ``limit`` characters."""
    line = " ".join(shown(str(message)).split())
    return line if len(line) <= limit else line[: limit - 3] + "..."


def _set_dotted(tree: dict[str, Any], dotted: str, value: Any) -> None:
    keys = dotted.split(".")
    node = tree
    for k in keys[:-1]:
        nxt = node.setdefault(k, {})
        if not isinstance(nxt, dict):
            raise BipedError(f"--set {clip(dotted, 80)}: '{clip(k, 40)}' is not a section")
        node = nxt
    node[keys[-1]] = value


def parse_override(item: str) -> tuple[str, Any]:
    """``"a.b=value"`` -> ``("a.b", YAML-parsed value)`` (a value YAML cannot read stays a string)."""
    if "=" not in item:
        raise BipedError(f"--set expects key=value, got {short(item)}")
    key, raw = item.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise BipedError(f"--set expects key=value, got {short(item)}")
    try:
        value = safe_yaml(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    return key, value


def check_stop_within(cfg: "Config", duration: float | None) -> None:
    """A stop (sim.stop_at_s) must come before the end of an explicit ``--duration``; without one the walk is
    lengthened to the stop plus its settling time (simulation.walk_duration; also over a config's sim.duration_s)."""
    if duration is not None and cfg.sim.stop_at_s is not None and cfg.sim.stop_at_s >= cfg.sim.duration_s:
        raise BipedError(f"--stop-at {cfg.sim.stop_at_s:g} s is not before the end of the walk (--duration "
                         f"{cfg.sim.duration_s:g} s); stop earlier, or give no duration to walk until the stop + 6 s")


def config_keys(model: type[BaseModel] | None = None, prefix: str = "") -> list[str]:
    """Every leaf key of the config, dotted (as --set takes them), in the config's order."""
    model = model or Config
    out = []
    for name, info in model.model_fields.items():
        sub = info.annotation if isinstance(info.annotation, type) and issubclass(info.annotation, BaseModel) else None
        out += config_keys(sub, f"{prefix}{name}.") if sub is not None else [f"{prefix}{name}"]
    return out


def nearest_key(key: str) -> str | None:
    """The config key closest to a mistyped one (difflib), or None when nothing is close."""
    keys = config_keys()
    got = difflib.get_close_matches(key, keys, n=1, cutoff=0.75)
    if not got:  # the last part alone, within the section it names
        section, _, leaf = key.rpartition(".")
        same = [k for k in keys if k.rpartition(".")[0] == section]
        leaf_hit = difflib.get_close_matches(leaf, [k.rpartition(".")[2] for k in same], n=1, cutoff=0.6)
        got = [f"{section}.{leaf_hit[0]}"] if leaf_hit and section else []
    return got[0] if got else None


def format_validation_error(err: ValidationError) -> str:
    """One line naming the first bad key and why."""
    e = err.errors()[0]
    loc = ".".join(str(p) for p in e["loc"]) or "config"
    if e["type"] == "extra_forbidden":
        near = nearest_key(loc)
        return clip(f"unknown config key '{loc}'" + (f"; did you mean '{near}'? (biped config lists every key)"
                                                      if near else "; biped config lists every key"))
    msg = e["msg"].removeprefix("Value error, ")
    if "input" in e and e["type"] != "missing" and not isinstance(e["input"], dict):
        return clip(f"config key '{loc}': {msg} (got {short(e['input'])})")
    return clip(f"config key '{loc}': {msg}")


#: a config, study or calibration file is a few KB; a larger one would take the YAML parser long (about 7 s per MB)
MAX_YAML_BYTES = 256 * 1024


def check_yaml_size(src: Path, what: str) -> None:
    size = os.stat(src).st_size
    if size > MAX_YAML_BYTES:
        raise BipedError(f"{what} {src} is {size:,} bytes; at most {MAX_YAML_BYTES // 1024} KiB are read")


def read_yaml_file(src: Path, what: str = "config file") -> Any:
    """A YAML file's content, or a one-line BipedError."""
    check_input(src, what)
    check_yaml_size(src, what)
    try:
        return safe_yaml(read_text(src))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise BipedError(clip(f"{what} {src} is not valid YAML: {first}")) from None
    except OSError as exc:
        raise BipedError(f"cannot read {what} {src}: {exc.strerror}") from None


def bundled_config(path: str | Path) -> Path:
    """``path`` itself if it exists, else the bundled config of that name (``experiment.yaml`` or
    ``configs/experiment.yaml`` from any folder, the installed package's copy), else ``path``."""

    p = Path(path)
    if p.exists() or p.is_absolute():  # an absolute path is the user's file, found or not
        return p
    parts = p.parts
    if len(parts) == 1 or (len(parts) >= 2 and parts[-2] in ("configs", "studies")):
        rel = Path(*parts[-2:]) if len(parts) >= 2 and parts[-2] == "studies" else Path(parts[-1])
        for name in (rel, rel.with_suffix(".yaml")):
            if (CONFIGS / name).is_file():
                return CONFIGS / name
    return p


def load_config(path: str | Path | None = None, overrides: list[str] | None = None,
                values: dict[str, Any] | None = None) -> Config:
    """Read a YAML config (or the bundled default), apply ``--set`` overrides, then typed
    ``values`` (dotted key -> value, not parsed: CLI options such as a file path), validate."""

    src = bundled_config(path) if path is not None else DEFAULT_CONFIG
    loaded = read_yaml_file(src)
    if loaded is None:
        loaded = {}
    if not isinstance(loaded, dict):
        raise BipedError(f"config file {src} must hold a mapping of sections")
    tree: dict[str, Any] = loaded
    for item in overrides or []:
        key, value = parse_override(item)
        _set_dotted(tree, key, value)
    for key, value in (values or {}).items():
        _set_dotted(tree, key, value)
    try:
        return Config.model_validate(tree)
    except ValidationError as err:
        raise BipedError(format_validation_error(err)) from None


def config_to_yaml(cfg: BaseModel) -> str:
    return yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False)
