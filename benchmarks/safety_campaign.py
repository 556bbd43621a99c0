"""The safety campaign (:mod:`fpm_drake.campaign`) from the command line.

    python benchmarks/safety_campaign.py [--runs 1000] [--workers 2] [--markdown]

Target: zero collisions caused by the robot (it drove toward the obstacle at
the contact, see fpm_drake.simulation.RunMonitor.classify_contact); strikes
by moving obstacles on a robot at rest or moving away are reported apart.
"""

import argparse
import json
import multiprocessing
import sys
import tempfile
import time

from fpm_drake.campaign import markdown, run_campaign, tally


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=multiprocessing.cpu_count())
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    start = time.perf_counter()
    rows = run_campaign(range(args.first_seed, args.first_seed + args.runs), args.workers)
    wall = time.perf_counter() - start
    result = tally(rows)
    if args.markdown:
        print(markdown(result, args.runs, wall))
    else:
        print(json.dumps(result, indent=2))
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as handle:
        json.dump(rows, handle)
        print(f"per-run rows: {handle.name}", file=sys.stderr)


if __name__ == "__main__":
    main()
