import sys

from bipedcli.cli.app import main

sys.exit(main())
