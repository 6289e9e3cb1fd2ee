"""Work-precision benchmark of ancf_runtime side by side with Exudyn (ANCFCable2D).

    python benchmarks/work_precision.py [--quick] [--scenes ...]   # or python -m benchmarks.work_precision

Writes benchmarks/results/work_precision[_quick].md, .json and one PNG per scene. The benchmark
lives in benchmarks/precision/ (its method: benchmarks/precision/main.py).
"""

import os
import sys
from pathlib import Path

# One BLAS thread on both sides, set before numpy loads: on this 2-core machine an OpenBLAS
# worker left spinning after the result assembly's multi-column solve competed with the timed
# runs (measured: Exudyn 30 -> 52 ms and our medians doubled on the 4-element pendulum).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

if not __package__:  # run as a file: the repository root instead of benchmarks/ on the path
    sys.path[0] = str(Path(__file__).resolve().parent.parent)

from benchmarks.precision.main import main

if __name__ == "__main__":
    sys.exit(main())
