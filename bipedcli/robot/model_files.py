"""Every file a robot model reads: the MJCF, the files it ``<include>``s (recursively) and its assets (meshes,
height fields, skins, textures, sub-models), found as MuJoCo finds them, before MuJoCo opens any of them.

Each is checked to be a regular file (a FIFO would block MuJoCo's ``open()`` forever, ``/dev/zero`` would be
read without end) and hashed into the model's one sha256 (a result's fingerprint and provenance), so that an
included file or a mesh edited in place is not taken for its former self.

MuJoCo 4 looks for an included file, and for an asset, first beside the main file (an asset under the
compiler's ``meshdir`` / ``texturedir`` / ``assetdir``), then beside the file that names it: every candidate
that exists is covered (one it does not read costs a recomputation at worst, never a stale result).
"""

from __future__ import annotations

import hashlib
import json
import os
import xml.etree.ElementTree as ET
from pathlib import Path

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import check_input, read_bytes, shown
from bipedcli.infra.outputs import sha256_file
from bipedcli.robot.checks import MAX_BODIES, MAX_GEOMS

#: the most files one model may read (includes and assets)
MAX_FILES = 1000
#: the asset elements that name files, their attributes, and the compiler folder they are looked up in
ASSETS = {"mesh": (("file",), "meshdir"), "hfield": (("file",), "meshdir"), "skin": (("file",), "meshdir"),
          "texture": (("file", "fileright", "fileleft", "fileup", "filedown", "filefront", "fileback"),
                      "texturedir"),
          "model": (("file",), None)}


def _parse(path: Path):
    """The XML root of ``path`` (a regular file, checked), or None where it is no XML (MuJoCo says why)."""
    try:
        return ET.fromstring(read_bytes(path))
    except ET.ParseError:
        return None
    except OSError as exc:
        raise BipedError(f"cannot read robot model file {shown(path)}: {exc.strerror or exc}") from None


def _existing(candidates) -> list[Path]:
    out = []
    for c in candidates:
        if os.path.lexists(c) and c not in out:
            out.append(c)
    return out


def model_files(path) -> list[Path]:
    """The main MJCF, then every included and asset file that exists where MuJoCo looks for it, each checked
    to be a regular file (BipedError, one line, naming the file and what includes it); opens nothing else."""
    main = Path(os.path.abspath(path))
    check_input(main, "robot model")
    base = main.parent
    files, assets, compiler = [main], [], {}
    todo, count = [main], {"body": 0, "geom": 0}
    while todo:
        doc = todo.pop(0)
        root = _parse(doc)
        if root is None:
            continue
        for el in root.iter():
            if el.tag in count:
                count[el.tag] += 1
            if el.tag == "include" and el.get("file"):
                name = el.get("file")
                for p in _existing([base / name, doc.parent / name]):
                    _add(files, p, doc, "included file")
                    todo.append(p)
            elif el.tag == "compiler":
                compiler.update({k: v for k, v in el.attrib.items() if k in ("meshdir", "texturedir", "assetdir",
                                                                           "strippath")})
            elif el.tag in ASSETS:
                attrs, _ = ASSETS[el.tag]
                assets += [(el.tag, el.get(a), doc) for a in attrs if el.get(a)]
    limits, plural = {"body": MAX_BODIES, "geom": MAX_GEOMS}, {"body": "bodies", "geom": "geoms"}
    for tag, n in count.items():  # before MuJoCo parses it (a 20,000-body file takes it seconds); checks.check_size
        if n > limits[tag]:  # counts the parsed spec again (<replicate> multiplies bodies)
            raise BipedError(f"robot model {shown(main)}: {n:,} {plural[tag]}; at most {limits[tag]:,} are simulated")
    for tag, name, doc in assets:
        for p in _existing(_asset_candidates(tag, name, doc, base, compiler)):
            _add(files, p, doc, f"{tag} file")
            if tag == "model":
                files += [f for f in model_files(p)[1:] if f not in files]
    return files


def _asset_candidates(tag: str, name: str, doc: Path, base: Path, compiler: dict) -> list[Path]:
    if compiler.get("strippath", "false").lower() == "true":
        name = Path(name).name
    p = Path(name)
    if p.is_absolute():
        return [p]
    folder_attr = ASSETS[tag][1]
    folder = (compiler.get(folder_attr) or compiler.get("assetdir") or "") if folder_attr else ""
    return [base / folder / p, doc.parent / p]


def _add(files: list[Path], p: Path, doc: Path, what: str) -> None:
    if p in files:
        return
    try:
        check_input(p, f"{what} of {shown(doc.name)}")
    except BipedError as exc:
        raise BipedError(f"robot model: {exc}") from None
    files.append(p)
    if len(files) > MAX_FILES:
        raise BipedError(f"robot model {shown(files[0])} reads more than {MAX_FILES} files (includes and assets)")


def model_digest(path) -> tuple[str | None, dict[str, str | None]]:
    """One sha256 for every file the model reads (the main file's own sha256 when it reads no other) and each
    file's sha256 by its path (relative to the main file's folder where it lies beneath it); (None, {}) if the
    model cannot be read."""
    try:
        files = model_files(path)
    except BipedError:
        return None, {}
    base = files[0].parent
    shas = {}
    for f in files:
        try:
            key = str(f.relative_to(base))
        except ValueError:
            key = str(f)
        shas[key] = sha256_file(f)
    if len(files) == 1:
        return next(iter(shas.values())), shas
    if any(v is None for v in shas.values()):
        return None, shas
    return hashlib.sha256(json.dumps(sorted(shas.items())).encode()).hexdigest(), shas
