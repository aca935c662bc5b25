"""The `linkfinger` command line.

Exit status: 0 success, 1 a check failed, 2 bad input (one line on stderr, never a traceback).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from linkfinger.pipeline import cache
from linkfinger.pipeline.cases.catalog import CASES, IN_PLANE_TIP_CASES, TITLES, in_plane_config, pose_box, stop_angles
from linkfinger.pipeline.config.loader import apply_override, default_toml, load_config
from linkfinger.pipeline.continuum.worker import spawn_environment
from linkfinger.pipeline.errors import BAD_INPUT, FAILED_ANALYSIS, InputError
from linkfinger.pipeline.output import OutputError, figure_png, json_safe, prepare_directory, write_atomic
from linkfinger.pipeline.progress import progress_bar

EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT = 0, 1, 2


class UsageError(InputError):
    """Wrong command-line usage (reported like any bad input, exit 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse prints multi-line usage; we promise one line
        # main() prefixes "linkfinger: error:"; a subcommand's prog is "linkfinger cad": say "cad: ..."
        command = self.prog.removeprefix("linkfinger").strip()
        raise UsageError(f"{command}: {message}" if command else message)


def _common(parser: argparse.ArgumentParser, out: bool = False, json_flag: bool = True) -> None:
    parser.add_argument("--config", metavar="FILE", help="TOML design file (default: the paper's design)")
    parser.add_argument(
        "--set", dest="overrides", metavar="KEY=VALUE", action="append", default=[],
        help="override one parameter, e.g. --set linkage.AB=42 (repeatable)",
    )
    parser.add_argument("--no-cache", action="store_true",
                        help="neither read nor write the cache of analyses: continuum solutions, sweeps, "
                             "strength and print-readiness results (see README, Cache)")
    if json_flag:
        parser.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")
    if out:
        parser.add_argument("--out", metavar="DIR", help="directory for figures and files")


# Upper bounds keep a typo (--poses 10000000) from running for hours or exhausting memory.
MAX_POSES = 100_000
MAX_GRID = 316  # like fea.sweep_grid: 316 x 316 ~ 10^5 poses
MAX_LEVELS = 8  # the finest level has 2^(levels-1) times the coarsest level's elements


def _check_count(flag: str, value: int, low: int, high: int) -> None:
    if not low <= value <= high:
        raise UsageError(f"{flag} = {value}: must be an integer >= {low} and <= {high}")


def _pair(text: str) -> tuple[float, float]:
    try:
        cd, dg = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected CD,DG in mm (e.g. 36.5,38), got {text!r}") from None
    return cd, dg


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("linkfinger")
    except PackageNotFoundError:  # run from a source tree that was not installed
        return "(not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="linkfinger", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"linkfinger {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser("init", help="write a commented default design file")
    p.add_argument("path", nargs="?", default="linkfinger.toml", help="file to write (default linkfinger.toml)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")

    p = sub.add_parser("kinematics", help="joint angles, points, range and mobility of the linkage")
    _common(p, out=True)
    p.add_argument("--cd", type=float, metavar="MM", help="proximal string length C-D (needs --dg)")
    p.add_argument("--dg", type=float, metavar="MM", help="distal string length D-G (needs --cd)")
    p.add_argument("--poses", type=int, default=8, metavar="N",
                   help="poses along the extension-to-flexion path when no --cd/--dg (default 8)")

    p = sub.add_parser("cad", help="phalanx STL/3MF, assembly at a pose, print-readiness checks")
    _common(p)
    p.add_argument("--out", metavar="DIR", required=True, help="directory for the STL/3MF files")
    p.add_argument("--pose", type=_pair, metavar="CD,DG", help="pose of the assembly STL (default: straight)")
    p.add_argument("--slice", action="store_true", help="add PrusaSlicer's time and filament estimates")

    p = sub.add_parser("fea", help="frame FEA of one load case: stresses, safety factor, pose sweep")
    _common(p, out=True)
    p.add_argument("--pose", type=_pair, metavar="CD,DG", help="pose to detail (default: the sweep's worst)")
    p.add_argument("--sweep", type=int, metavar="N",
                   help="poses per axis of the (CD, DG) sweep grid (default fea.sweep_grid)")
    p.add_argument("--case", default="pinch", metavar="NAME",
                   help="load case to detail: pinch (default), grasp, dorsal or lateral")

    p = sub.add_parser("check", help="CI gate: worst-case FoS >= limit and every part print-ready")
    _common(p)
    p.add_argument("--min-fos", type=float, metavar="X", help="required safety factor (default check.min_fos)")
    p.add_argument("--no-advice", action="store_true",
                   help="do not look for what to change when the design fails or is marginal (the verdict alone)")

    p = sub.add_parser("converge", help="mesh-convergence study (Richardson/GCI) and continuum verification")
    _common(p, out=True)
    p.add_argument("--levels", type=int, default=4, metavar="N", help="refinement levels, >= 3 (default 4)")
    p.add_argument("--pose", type=_pair, metavar="CD,DG", help="pose to study (default: the sweep's worst)")

    p = sub.add_parser("frame", help="solve any 2D frame given in a TOML file")
    p.add_argument("model", metavar="MODEL.toml", help="frame description ([[node]], [[element]], ...)")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")

    p = sub.add_parser("report", help="write the full report (HTML, Markdown, JSON, figures) and print the verdict")
    _common(p, json_flag=False)
    p.add_argument("--out", metavar="DIR", required=True, help="output directory")
    return parser


def cmd_init(args) -> int:
    path = Path(args.path)
    if path.is_dir():
        raise OutputError(f"init '{path}': is a directory, expected the path of the file to write")
    if path.exists() and not args.force:
        raise OutputError(f"init '{path}': file exists (use --force to overwrite)")
    write_atomic(path, default_toml())
    print(f"wrote {path}")
    return EXIT_OK


def cmd_kinematics(args) -> int:
    from linkfinger.cad import kinematics
    from linkfinger.pipeline.report.kinematics import figures, kinematics_data, terminal_table

    config = load_config(args.config, args.overrides)
    linkage = config.design.linkage
    if (args.cd is None) != (args.dg is None):
        raise UsageError("kinematics: --cd and --dg go together (give both, or neither)")
    if args.cd is not None:
        lengths = [(args.cd, args.dg)]
    else:
        _check_count("--poses", args.poses, 2, MAX_POSES)
        lengths = kinematics.coupled_path(linkage, args.poses)
    data = kinematics_data(linkage, lengths)
    if args.out:
        out = prepare_directory(args.out)
        for name, png in figures(linkage).items():
            write_atomic(out / name, png)
    if args.json:
        print(json.dumps(json_safe(data), indent=2, allow_nan=False))
    else:
        print(terminal_table(data))
        if args.out:
            print(f"figures written to {args.out}")
    return EXIT_OK


def cmd_cad(args) -> int:
    from linkfinger.cad.kinematics import pose as kinematic_pose
    from linkfinger.pipeline.parts.readiness import readiness, readiness_data, write_part_files
    from linkfinger.pipeline.report import parts as parts_report

    config = load_config(args.config, args.overrides)
    if args.pose is not None:
        kinematic_pose(config.design.linkage, *args.pose)  # a pose outside the stroke is bad input
    written = write_part_files(config, args.out, args.pose)
    ready = readiness(config, slice_parts=args.slice, progress=not args.json)
    data = readiness_data(ready)
    data["files"] = {name: str(path) for name, path in written.items()}
    if args.json:
        print(json.dumps(json_safe(data), indent=2, allow_nan=False))
    else:
        print(parts_report.terminal_text(ready))
        print(f"files written to {args.out}: {', '.join(written)}")
    return EXIT_OK if data["passed"] else EXIT_CHECK_FAILED


def cmd_fea(args) -> int:
    from linkfinger.pipeline.finger.load_case import materials
    from linkfinger.pipeline.finger.sweep import SWEEP_STEPS, run_fea
    from linkfinger.pipeline.report.fea import fea_data, terminal_text
    from linkfinger.pipeline.report.fea_figures import deformed_figure, sweep_figure
    from linkfinger.pipeline.verdict import evaluate

    config = load_config(args.config, args.overrides)
    if args.case not in CASES:
        raise UsageError(f"fea: --case = {args.case!r}: must be one of {', '.join(CASES)}")
    if args.sweep is not None:
        _check_count("--sweep", args.sweep, 2, MAX_GRID)
    if args.case not in IN_PLANE_TIP_CASES:
        return _fea_case(config, args)
    case_config = in_plane_config(config, args.case)
    box = pose_box(config, args.case)
    if args.pose is not None and args.case == "dorsal":
        raise UsageError("fea: --pose does not apply to --case dorsal (the load drives the finger to its "
                         "full-flexion stops: that is the pose it is checked at)")
    angles = stop_angles(config) if args.case == "dorsal" else None
    with progress_bar("fea sweep", SWEEP_STEPS, quiet=args.json) as tick:
        detail, result_sweep = run_fea(case_config, args.pose, args.sweep, tick, box, angles)
    # the verdict is the gate's, over the configured sweep, whatever --sweep shows
    own_sweep = args.case == "pinch" and (args.sweep is None or args.sweep == config.fea.sweep_grid)
    verdict = evaluate(config, progress=not args.json, sweep_result=result_sweep if own_sweep else None)
    if args.out:
        out = prepare_directory(args.out)
        yield_strength = materials(config)[0].yield_strength
        write_atomic(out / "fea_deformed.png", figure_png(deformed_figure(detail, yield_strength)))
        write_atomic(out / "fea_sweep.png", figure_png(sweep_figure(result_sweep, config.check.min_fos)))
    if args.json:
        data = fea_data(case_config, detail, result_sweep, verdict)
        data["case"] = _case_summary(verdict, args.case)
        print(json.dumps(json_safe(data), indent=2, allow_nan=False))
    else:
        print(f"load case: {args.case} ({TITLES[args.case]})")
        print(terminal_text(case_config, detail, result_sweep, verdict))
    return EXIT_OK if verdict.passed else EXIT_CHECK_FAILED


def _case_summary(verdict, case: str) -> dict:
    """The case's own lowest mode in the verdict (None: the case is not in check.cases or has no load)."""
    entry = verdict.cases.get(case)
    return {"name": case, "title": TITLES[case], "in_gate": entry is not None,
            "fos": entry["fos"] if entry else None, "governing": entry["governing"] if entry else None}


def _fea_case(config, args) -> int:
    """`fea --case grasp|lateral`: the case's own analysis, then the verdict."""
    from linkfinger.pipeline.report.cases import case_detail
    from linkfinger.pipeline.verdict import evaluate

    if args.pose is not None and args.case == "grasp":
        raise UsageError("fea: --pose does not apply to --case grasp (the grasp closes the finger "
                         "on the cylinder: the pose follows)")
    data, text = case_detail(config, args.case, args.pose)
    verdict = evaluate(config, progress=not args.json)
    if args.json:
        print(json.dumps(json_safe({"case": {**_case_summary(verdict, args.case), **data},
                                    "verdict": verdict.to_dict()}), indent=2, allow_nan=False))
    else:
        print(f"load case: {args.case} ({TITLES[args.case]})")
        print(text)
        print()
        for line in verdict.lines:
            print(line)
    return EXIT_OK if verdict.passed else EXIT_CHECK_FAILED


CHECK_MODES_SHOWN = 6


def _fos(value: float) -> str:
    return "inf" if value == float("inf") else f"{value:.2f}"


def cmd_check(args) -> int:
    from linkfinger.pipeline.advice import advise
    from linkfinger.pipeline.verdict import evaluate

    config = load_config(args.config, args.overrides)
    if args.min_fos is not None:
        config = apply_override(config, "check.min_fos", args.min_fos)
    verdict = evaluate(config, progress=not args.json)
    if verdict.marginal and not args.no_advice:  # what single change would pass (README "What to change")
        verdict = verdict.with_advice(advise(config, verdict, progress=not args.json))
    if args.json:
        print(json.dumps(json_safe(verdict.to_dict()), indent=2, allow_nan=False))
    else:
        for line in verdict.lines:
            print(line)
        print("load cases: " + "; ".join(f"{case} FoS {_fos(entry['fos'])}" for case, entry in verdict.cases.items()))
        for case, entry in verdict.cases.items():
            if entry.get("note"):
                print(f"  note ({case}): {entry['note']}")
        print(f"failure modes, most critical first ({len(verdict.modes)}; all in --json):")
        for m in verdict.modes[:CHECK_MODES_SHOWN]:
            print(f"  FoS {m.fos:6.2f}  [{m.load_case}] {m.mode} at {m.location}: {m.demand:.4g} of {m.capacity:.4g} "
                  f"{m.unit}")
        if verdict.advice is not None and verdict.advice["sensitivities"]:
            print(_sensitivity_text(verdict.advice))
    return EXIT_OK if verdict.passed else EXIT_CHECK_FAILED


def _sensitivity_text(advice: dict) -> str:
    """The parameters that move the FoS, most effective first: value, dFoS/dp, what it would take."""
    moving = [e for e in advice["sensitivities"] if e["dfos_dp"]]
    moving.sort(key=lambda e: -abs(e["dfos_dp"] * (e["value"] or 1.0)))
    cases = ", ".join((advice["fast_gate"] or {}).get("cases", []))
    lines = [f"sensitivity of the FoS (fast gate: the cases {cases} at their critical poses, the 2D Kt held; "
             f"{len(moving)} of {len(advice['sensitivities'])} parameters move it; all in --json):"]
    for e in moving:
        unit = f" {e['unit']}" if e["unit"] else ""
        per = f"/{e['unit']}" if e["unit"] else ""
        estimate, verified = e["estimate"], e.get("verified") or {}
        if verified.get("verified"):
            reach = f"FoS {verified['fos_after']:.2f} at {verified['to']:g}{unit} (full gate)"
        elif estimate:
            how = "fast gate" if estimate.get("solved") else "linear estimate"
            reach = f"FoS {advice['target_fos']:g} at {estimate['value']:.4g}{unit} ({how}); {e['status']}"
        else:
            reach = e["status"]
        lines.append(f"  {e['parameter']:<36} {e['value']:>9.4g}{unit:<7} dFoS/dp {e['dfos_dp']:+.3g}{per:<7} {reach}")
    return "\n".join(lines)


def cmd_converge(args) -> int:
    from linkfinger.pipeline.report import convergence as cr

    config = load_config(args.config, args.overrides)
    _check_count("--levels", args.levels, 3, MAX_LEVELS)
    data = cr.converge_data(config, args.levels, args.pose, progress=not args.json)
    if args.out:
        out = prepare_directory(args.out)
        for name, payload in {**cr.figures(data), **cr.fields(data)}.items():
            write_atomic(out / name, payload)
    if args.json:
        print(json.dumps(json_safe(cr.json_data(data)), indent=2, allow_nan=False))
    else:
        print(cr.terminal_text(data))
    return EXIT_OK


def cmd_frame(args) -> int:
    from linkfinger.pipeline.cli.frame_command import solve_frame_file

    data, text = solve_frame_file(args.model)
    print(json.dumps(json_safe(data), indent=2, allow_nan=False) if args.json else text)
    return EXIT_OK


def cmd_report(args) -> int:
    from linkfinger.pipeline.continuum.worker import verification_worker

    config = load_config(args.config, args.overrides)
    # the continuum verification's process starts first: its imports overlap the report's
    with verification_worker(config) as worker:
        from linkfinger.pipeline.report.document import write_report

        document = write_report(config, args.out, worker=worker)
    out = Path(args.out)
    print(f"report written to {out / 'report.html'} (also report.md and report.json)")
    for line in document["verdict"]["lines"]:
        print(line)
    return EXIT_OK if document["verdict"]["passed"] else EXIT_CHECK_FAILED


COMMANDS = {
    "init": cmd_init, "kinematics": cmd_kinematics, "cad": cmd_cad, "fea": cmd_fea, "check": cmd_check,
    "converge": cmd_converge, "frame": cmd_frame, "report": cmd_report,
}


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        # in the environment, so that spawned workers see it too; restored after, since main() may be
        # called again in this process (tests, scripts)
        with spawn_environment({cache.OFF_ENV: "1"} if getattr(args, "no_cache", False) else {}):
            return COMMANDS[args.command](args)
    except BAD_INPUT + FAILED_ANALYSIS as exc:
        # a design the analysis cannot carry is refused like bad input: exit 1 means "checked and failed"
        print(f"linkfinger: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("linkfinger: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
