"""Run the experiments and regenerate every figure: the same as ``smtplan experiments``.

python experiments/run_experiments.py [--norms hard|soft|both] [--out DIR] [--study N]
"""

import sys

from smtplan.cli import main

if __name__ == "__main__":
    sys.exit(main(["experiments", *sys.argv[1:]]))
