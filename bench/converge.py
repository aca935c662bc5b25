"""Time `linkfinger converge` on the default design in a fresh process, and the continuum
verification on its own (target: under 60 s each on this 2-core machine).

Run from the repository root: python bench/converge.py
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_SECONDS = 60.0


def main() -> int:
    t0 = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "linkfinger.pipeline.cli.main", "converge"], cwd=ROOT,
                         capture_output=True, text=True)
    cli_seconds = time.perf_counter() - t0
    t0 = time.perf_counter()
    code = ("from linkfinger.pipeline.config.loader import load_config; "
            "from linkfinger.pipeline.continuum import verification as cv; "
            "from linkfinger.pipeline.report.convergence import markdown_tables; "
            "d = cv.continuum_verification(load_config(), (33.0, 33.0)); print(markdown_tables(cv.summary(d)))")
    cont = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    cont_seconds = time.perf_counter() - t0
    t0 = time.perf_counter()
    kt = subprocess.run([sys.executable, "-c", "from linkfinger.pipeline.config.loader import load_config; "
                         "from linkfinger.pipeline.continuum.hole_kt import hole_kt_factors; "
                         "print(hole_kt_factors(load_config(), (33.0, 33.0))['fos'])"],
                        cwd=ROOT, capture_output=True, text=True)
    kt_seconds = time.perf_counter() - t0
    def verdict(seconds):
        return "PASS" if seconds < TARGET_SECONDS else "MISS"

    print(f"{'task':52s} {'seconds':>8s} {'exit':>5s}  target {TARGET_SECONDS:g} s")
    print(f"{'linkfinger converge (python -m ...cli.main)':52s} {cli_seconds:8.1f} {run.returncode:5d}  "
          f"{verdict(cli_seconds)}")
    print(f"{'continuum_verification (2D x3 levels, 3D prox. x3)':52s} {cont_seconds:8.1f} {cont.returncode:5d}  "
          f"{verdict(cont_seconds)}")
    print(f"{'hole_kt_factors (cold process)':52s} {kt_seconds:8.1f} {kt.returncode:5d}")
    print()
    print(cont.stdout if cont.returncode == 0 else cont.stderr[-2000:])
    return max(run.returncode, cont.returncode, kt.returncode)


if __name__ == "__main__":
    sys.exit(main())
