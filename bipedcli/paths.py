"""Where the project's bundled folders live (the repository root of an editable install)."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
DEMOS = ROOT / "demos"
MODELS = ROOT / "models"
RESULTS = ROOT / "results"
DEFAULT_CONFIG = CONFIGS / "default.yaml"
DEFAULT_DEMO = DEMOS / "moore2015_subject7_rawdata.txt"
