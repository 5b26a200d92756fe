"""``python -m smtplan``: the command-line interface."""

import sys

from smtplan.cli import main

sys.exit(main())
