"""Table I of the paper, reproduced: every smooth-path method on every navigate action of the paper's plan.

    python benchmarks/bench_paths.py [scenarios/paper_delivery.yaml] [--methods ...] [--repeats 5]
        [--time-limit 60] [--out results/paths]

A thin wrapper of :func:`drake_mapp.trajectory.benchmark.run_path_benchmark` (also ``drake-mapp bench``).
"""

from __future__ import annotations

import sys
from pathlib import Path

from drake_mapp.trajectory.benchmark import main

if __name__ == "__main__":
    arguments = sys.argv[1:]
    if not arguments or arguments[0].startswith("-"):
        arguments = [str(Path(__file__).resolve().parents[1] / "scenarios" / "paper_delivery.yaml"), *arguments]
    sys.exit(main(arguments))
