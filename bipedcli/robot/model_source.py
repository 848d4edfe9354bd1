"""Where ``robot.model`` points: a path, a bundled model's name, or a model inside an installed package.

``"PACKAGE:PATH"`` (``gymnasium:envs/mujoco/assets/walker2d_v5.xml``) is the file PATH inside the installed
Python package PACKAGE, found with ``importlib`` without importing the package, and read in place (MuJoCo
resolves its includes and assets from there): nothing of it is copied into this repository or an output
folder. The provenance names the package, its version and the file's sha256 (``source_info``).
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import re
from dataclasses import dataclass
from pathlib import Path

from bipedcli.infra.errors import BipedError

#: "package:path": a Python package name (two characters at least, so that "C:\\model.xml" stays a path)
_PACKAGE_REF = re.compile(r"^([A-Za-z_][A-Za-z0-9_.]+):(?!//)(.+)$")
#: how to install a package that provides models (the optional extras of bipedcli's pyproject.toml)
INSTALL_HINT = {"gymnasium": "pip install bipedcli[gymnasium]", "dm_control": "pip install dm_control"}


@dataclass(frozen=True)
class PackageRef:
    package: str
    path: str  # inside the package, "/"-separated


def package_ref(model: str | None) -> PackageRef | None:
    """``"pkg:path"`` split, or None for a plain path or name."""
    if not model:
        return None
    m = _PACKAGE_REF.match(model)
    if m is None or Path(model).exists():
        return None
    return PackageRef(m.group(1), m.group(2).lstrip("/"))


def package_dir(package: str) -> Path | None:
    """The installed package's folder (the top-level package's), or None if it is not installed."""
    top = package.split(".")[0]
    try:
        spec = importlib.util.find_spec(top)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    base = Path(next(iter(spec.submodule_search_locations)))
    return base.joinpath(*package.split(".")[1:])


def resolve(ref: PackageRef) -> Path:
    """The file of ``pkg:path``; BipedError in one line if the package is not installed or lacks the file."""
    base = package_dir(ref.package)
    if base is None:
        hint = INSTALL_HINT.get(ref.package.split(".")[0], f"pip install {ref.package.split('.')[0]}")
        raise BipedError(f"robot model {ref.package}:{ref.path}: the package {ref.package} is not installed ({hint})")
    path = (base / ref.path).resolve()
    if base.resolve() not in path.parents:
        raise BipedError(f"robot model {ref.package}:{ref.path}: the path leaves the package {ref.package}")
    if not path.is_file():
        raise BipedError(f"robot model {ref.package}:{ref.path}: no such file in the installed {ref.package} ({base})")
    return path


def package_version(package: str) -> str | None:
    """The installed distribution's version of a top-level package (None if unknown)."""
    top = package.split(".")[0]
    for dist in (top, top.replace("_", "-")):
        try:
            return importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            continue
    names = importlib.metadata.packages_distributions().get(top, [])
    for dist in names:
        try:
            return importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            continue
    return None


def source_info(model: str | None) -> dict:
    """For the provenance: the package and its version of a ``pkg:path`` model ({} for a file or bundled name)."""
    ref = package_ref(model)
    if ref is None:
        return {}
    return {"robot_model_package": ref.package, "robot_model_package_version": package_version(ref.package),
            "robot_model_ref": f"{ref.package}:{ref.path}"}
