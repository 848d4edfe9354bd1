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
