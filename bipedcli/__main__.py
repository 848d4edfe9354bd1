import sys

from bipedcli.cli.app import console

sys.exit(console())
