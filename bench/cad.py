"""Time to build (and, with cad.printability, check) the three phalanx solids of the default design.

Run: python bench/cad.py [repeats]. Target: build all parts in < 1 s.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

# run as a script, this file's folder is first on sys.path and its name shadows the cad package
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from linkfinger.cad import clearance, export, solids  # noqa: E402
from linkfinger.cad.design import Design  # noqa: E402


def main(repeats: int = 3) -> None:
    design = Design()
    builds = []
    for _ in range(repeats):
        solids._build_all.cache_clear()
        start = time.perf_counter()
        parts = solids.build_parts(design)
        triangles = sum(p.num_tri() for p in parts.values())  # forces manifold3d's lazy booleans
        builds.append(time.perf_counter() - start)
    print(f"build 3 parts: best {min(builds):.3f} s of {repeats} ({triangles} triangles)")

    start = time.perf_counter()
    stl = {part: export.part_stl(design, part) for part in solids.PART_NAMES}
    print(f"export 3 STL: {time.perf_counter() - start:.3f} s ({sum(map(len, stl.values()))} bytes)")

    start = time.perf_counter()
    report = clearance.clearance_report(design)
    print(f"clearance (9 x 9 poses): {time.perf_counter() - start:.3f} s, min gap {report.min_gap:.3f} mm, "
          f"collides={report.collides}")

    try:
        from linkfinger.cad.printability import check_printability_in_best_orientation
    except ImportError:
        print("cad.printability not available: check skipped")
        return
    start = time.perf_counter()
    failed = {}
    for part in solids.PART_NAMES:
        _, result = check_printability_in_best_orientation(export.part_mesh(design, part))
        failed[part] = [c.name for c in result.checks if not c.passed]
    print(f"printability check 3 parts: {time.perf_counter() - start:.3f} s; failed checks: {failed}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
