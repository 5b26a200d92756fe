"""Run every benchmark: the same as ``smtplan bench`` (see :mod:`smtplan.app.bench.driver`).

python experiments/bench.py [--quick] [--only NAME ...] [--skip NAME ...] [--out DIR]
                            [--timeout-s S] [--up-python PATH]
"""

import sys

from smtplan.app.bench.common import run_main
from smtplan.app.bench.driver import main

if __name__ == "__main__":
    sys.exit(run_main(main))
