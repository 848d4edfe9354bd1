"""Where the bundled assets live: package data, found with importlib.resources.

``models/``, ``configs/`` and ``demos/`` at the top of the repository are the source
of truth; the build installs them as the packages ``bipedcli.models``,
``bipedcli.configs`` and ``bipedcli.demos`` (see pyproject.toml), and an editable
install maps the same names onto the repository's folders. So an installed
bipedcli never looks at the folder around it, whatever the working directory.
Default output folders (``results/...``) are relative to the working directory.
"""

from importlib.resources import files
from pathlib import Path


def _asset_dir(package: str) -> Path:
    return Path(str(files(package)))


CONFIGS = _asset_dir("bipedcli.configs")
DEMOS = _asset_dir("bipedcli.demos")
MODELS = _asset_dir("bipedcli.models")
DEFAULT_CONFIG = CONFIGS / "default.yaml"
DEFAULT_DEMO = DEMOS / "moore2015_subject7_rawdata.txt"


def demo_source(path: str | None) -> Path:
    """A demonstration's path: null = the bundled recording; a relative path that names nothing here but a bundled
    demonstration (``demos/``, e.g. ``robot_walk``) is that one, from any folder; anything else as given (an
    absolute path is the user's file, never replaced by a bundled one)."""
    if not path:
        return DEFAULT_DEMO
    p = Path(path)
    if not p.is_absolute() and not p.exists() and (DEMOS / p).exists():
        return DEMOS / p
    return p
