"""Benchmark of reliability: the scenario-loader fuzz and the random-world property run at a large size,
printing their counts (scenarios tried, solved, refused correctly, violations found; the last must be 0).

    python benchmarks/bench_reliability.py [--scenarios 5000] [--worlds 60] [--seed 0]
"""

from __future__ import annotations

import argparse
import sys

from drake_mapp.environment import machine_description
from drake_mapp.testing.fuzz import fuzz_missions, fuzz_scenario_loading


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", type=int, default=5000, help="malformed scenario files to load")
    parser.add_argument("--worlds", type=int, default=60, help="random worlds to plan end to end")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    print(f"machine: {machine_description()}")
    loading = fuzz_scenario_loading(args.scenarios, seed=args.seed)
    print("\n| scenario fuzz | tried | loaded | refused correctly | violations | seconds |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    print(f"| loader | {loading.tried} | {loading.loaded} | {loading.refused} | {len(loading.violations)} "
          f"| {loading.seconds:.1f} |")
    missions = fuzz_missions(args.worlds, seed=args.seed)
    print("\n| random worlds | tried | solved | refused correctly | gave up | misreported | violations | seconds |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    print(f"| plan_mission | {missions.tried} | {missions.solved} | {missions.refused_correctly} | {missions.gave_up} "
          f"| {len(missions.misreported)} | {len(missions.violations)} | {missions.seconds:.1f} |")
    for detail in [*loading.violations, *missions.misreported, *missions.violations][:20]:
        print(f"  - {detail}")
    return 0 if not loading.violations and not missions.violations else 1


if __name__ == "__main__":
    sys.exit(main())
