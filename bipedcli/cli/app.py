"""The ``biped`` command line: learn -> walk -> perturb sweep -> report.

Every command takes ``--config FILE`` (YAML; default ``configs/default.yaml``) and
repeatable ``--set section.key=value`` overrides, writes the resolved config and
provenance into its output folder, and turns bad input into one line on stderr
and exit code 2.
"""

import sys

from bipedcli.cli import analyze, commands, study  # noqa: F401  (each registers its commands on the app)
from bipedcli.cli.common import app


def main() -> None:
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
