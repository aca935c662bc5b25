"""`linkfinger report`: every section the project can produce, as Markdown + JSON + figures."""

from __future__ import annotations

import datetime
import json
import os
import shutil
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from contextlib import nullcontext
from importlib import metadata
from pathlib import Path

from linkfinger.pipeline import cache
from linkfinger.pipeline.advice import advise
from linkfinger.pipeline.config.loader import Config, differences, parameters_hash, to_mapping
from linkfinger.pipeline.continuum.worker import FRAME_STUDY_LEVELS, verification_worker
from linkfinger.pipeline.finger.convergence import study_sections
from linkfinger.pipeline.output import json_safe, prepare_directory, write_atomic
from linkfinger.pipeline.progress import progress_bar
from linkfinger.pipeline.report.convergence import convergence_section
from linkfinger.pipeline.report.fea import fea_section
from linkfinger.pipeline.report.html import render_html
from linkfinger.pipeline.report.kinematics import kinematics_section
from linkfinger.pipeline.report.model import Section, markdown_table
from linkfinger.pipeline.report.modes import modes_section
from linkfinger.pipeline.report.part_figures import pictures_section
from linkfinger.pipeline.report.parts import parts_section
from linkfinger.pipeline.report.verdict_box import box_markdown
from linkfinger.pipeline.verdict import Verdict, cached_pose_sweep, cached_readiness, cached_strength, decide

SCHEMA_VERSION = 1


def parameters_section(config: Config) -> Section:
    changed = differences(config)
    rows = []
    for section, table in to_mapping(config).items():
        for key, value in table.items():
            name = f"{section}.{key}"
            shown = "automatic" if value is None else str(value)
            if name in changed:
                default = changed[name]["default"]
                shown = f"**{shown}** (default {'automatic' if default is None else default})"
            rows.append([name, shown])
    md = (
        f"{len(changed)} parameter(s) differ from the defaults (shown in bold).\n\n"
        + markdown_table(["parameter", "value"], rows)
    )
    return Section("parameters", "Design parameters", md, {"values": to_mapping(config), "changed": changed})


def provenance(config: Config) -> dict:
    versions = {}
    for dist in ("linkfinger", "numpy", "scipy", "manifold3d", "trimesh", "matplotlib"):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    return {
        "linkfinger_version": versions.pop("linkfinger"),
        "parameters_hash": parameters_hash(config),
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "dependencies": versions,
    }


def build_sections(config: Config, out: Path, tick=lambda: None, worker=None) -> tuple[list[Section], Verdict]:
    """Every section, in reading order, and the verdict; later sections reuse what earlier ones computed.

    The verification at the worst pose (the continuum models, the slowest part, and the frame's mesh
    study) runs in a second process while the other sections are built: ``worker``, a started
    ``VerificationWorker`` of ``config`` (default: one started here). ``tick`` is called after each
    section (progress).
    """
    def step(section):
        tick()
        return section

    # the worker starts now: it imports, cuts its sections and meshes its models while this process
    # sweeps the poses
    with verification_worker(config) if worker is None else nullcontext(worker) as worker, \
            ThreadPoolExecutor(max_workers=1) as beside:
        # each analysis is a pure function of the configuration (and of the slicer, for the readiness):
        # a report run again on an unchanged design reads them from the disk cache (pipeline.cache)
        detail, result_sweep = cached_pose_sweep(config)
        pose = (result_sweep.worst.CD, result_sweep.worst.DG)
        worker.verify(pose)
        # the print checks in a thread, after the sweep has built the solids: the slicer runs (their own
        # processes) then go on beside the strength instead of keeping this process waiting. One at a
        # time: beside the worker's 3D study, three at once (~85 MB each) took the peak past 1 GB
        failed = threading.Event()  # this thread failed: the readiness thread stops too (no more slicing)
        readying = beside.submit(cached_readiness, config, slice_parts=True, slicers_at_once=1, stop=failed)
        try:
            # the strength first: its corner factors (the plane models at the pose) are the ones the
            # worker's corner rows read last, from the disk cache, instead of solving them a second time
            strength = cached_strength(config, result_sweep)
            if cache.enabled():
                # the sections of the worker's finest frame level (its study's dearest part, ~0.8 s):
                # cut here, the worker reads them from the disk cache, and the two processes end together
                study_sections(config, FRAME_STUDY_LEVELS, first=FRAME_STUDY_LEVELS - 1)
        except BaseException:
            failed.set()
            raise
        ready = readying.result()
        kt = strength.hole_kt
        verdict = decide(config, result_sweep, strength, ready if config.check.require_print_ready else None)
        sections = [
            step(modes_section(config, verdict)),
            step(parameters_section(config)),
            step(kinematics_section(config)),
            step(parts_section(config, out, ready)),
            step(pictures_section(config)),
            step(fea_section(config, detail, result_sweep, kt, verdict)),
        ]
        verified, frame_study = worker.result()
    for name, data in verified["fields"].items():
        write_atomic(out / "fields" / name, data)
    return sections + [step(convergence_section(config, FRAME_STUDY_LEVELS, pose, verified, kt, frame_study))], verdict


def write_report(config: Config, out: str | Path, progress: bool = True, worker=None) -> dict:
    """Write report.html, report.md, report.json, figures/, fields/ and parts/ under ``out``; return the JSON.

    Everything is built in a staging folder inside ``out`` and moved into place only once the whole
    report exists, so a failure leaves ``out`` as it was (never a report with missing pieces).
    ``worker``: see :func:`build_sections`.
    """
    out = prepare_directory(out)
    stage = Path(tempfile.mkdtemp(prefix=".report-", dir=out))
    try:
        document = _write_report(config, stage, progress, worker)
        for path in sorted(p for p in stage.rglob("*") if p.is_file()):
            target = out / path.relative_to(stage)
            prepare_directory(target.parent, what="output directory")
            os.replace(path, target)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return document


def _write_report(config: Config, out: Path, progress: bool, worker=None) -> dict:
    with progress_bar("report sections", 7, quiet=not progress) as tick:
        sections, verdict = build_sections(config, out, tick, worker)
    if verdict.marginal:  # failing or marginal: say what to change (README "What to change")
        verdict = verdict.with_advice(advise(config, verdict, progress=progress))
    prov = provenance(config)
    document = {
        "schema_version": SCHEMA_VERSION,
        "provenance": prov,
        "verdict": verdict.to_dict(),
        "sections": {s.key: {"title": s.title, "passed": s.passed, "reasons": s.reasons, **s.data} for s in sections},
    }
    for section in sections:
        for name, png in section.figures.items():
            write_atomic(out / "figures" / name, png)
    md = ["# linkfinger report", "", box_markdown(document["verdict"]["box"]), "",
          f"linkfinger {prov['linkfinger_version']}, parameters {prov['parameters_hash']}, {prov['date']}", ""]
    for section in sections:
        md += [f"## {section.title}", "", section.markdown, ""]
    write_atomic(out / "report.md", "\n".join(md))
    write_atomic(out / "report.json", json.dumps(json_safe(document), indent=2, allow_nan=False))
    write_atomic(out / "report.html", render_html(sections, prov, document["verdict"]))
    return document
