"""Which bipedcli source this is: the commit recorded in every output's provenance.

The commit is the one of the bipedcli source that was built, never that of some
enclosing repository:

- running from a bipedcli checkout (an editable install), git is asked, but only when
  the package's parent folder is itself the top of a git work tree holding bipedcli's
  pyproject.toml;
- otherwise the commit stamped into ``_build_info.py`` at build time (setup.py does it,
  for wheels and sdists built from a checkout);
- else ``None`` (with the package version beside it).
"""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent.parent  # bipedcli/ (this file is bipedcli/infra/build_info.py)


def _git(root: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def checkout_commit(root: Path) -> str | None:
    """HEAD (with ``-dirty`` for uncommitted changes to tracked files) if ``root`` is a bipedcli checkout's top."""
    pyproject = root / "pyproject.toml"
    try:
        if 'name = "bipedcli"' not in pyproject.read_text():
            return None
    except OSError:
        return None
    top = _git(root, "rev-parse", "--show-toplevel")
    if top is None or Path(top).resolve() != root.resolve():
        return None  # not a work tree of its own: an enclosing repository is not ours
    head = _git(root, "rev-parse", "HEAD")
    if not head:
        return None
    dirty = _git(root, "status", "--porcelain", "--untracked-files=no")
    return head + ("-dirty" if dirty else "")


def stamped_commit() -> str | None:
    try:
        from bipedcli._build_info import COMMIT
    except ImportError:
        return None
    return COMMIT or None


@functools.lru_cache(maxsize=1)
def source_commit() -> str | None:
    """The commit of this bipedcli source, or None when it cannot be known."""
    return checkout_commit(PACKAGE_DIR.parent) or stamped_commit()
