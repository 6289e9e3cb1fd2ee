"""The hard-case suite: every integrator on the hardest runs, side by side with Exudyn.

    python benchmarks/hard_cases.py [--quick]   # or python -m benchmarks.hard_cases

Writes benchmarks/results/hard_cases[_quick].md and .json, and (full runs) sections 3.1-3.3 of
docs/report.md. The suite lives in benchmarks/hard/ (its method: benchmarks/hard/main.py).
"""

import sys
from pathlib import Path

if not __package__:  # run as a file: the repository root instead of benchmarks/ on the path
    sys.path[0] = str(Path(__file__).resolve().parent.parent)

from benchmarks.hard.main import main

if __name__ == "__main__":
    sys.exit(main())
