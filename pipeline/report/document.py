"""`linkfinger report`: every section the project can produce, as Markdown + JSON + figures."""

from __future__ import annotations

import datetime
import json
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from importlib import metadata
from pathlib import Path

from linkfinger.pipeline.config.loader import (
    Config,
    differences,
    parameters_hash,
    to_mapping,
)
from linkfinger.pipeline.continuum.hole_kt import hole_kt_factors
from linkfinger.pipeline.continuum.verification import verification
from linkfinger.pipeline.output import json_safe, prepare_directory, write_atomic
from linkfinger.pipeline.progress import progress_bar
from linkfinger.pipeline.report.convergence import convergence_section
from linkfinger.pipeline.report.fea import fea_section
from linkfinger.pipeline.report.html import render_html
from linkfinger.pipeline.report.kinematics import kinematics_section
from linkfinger.pipeline.report.model import Section, markdown_table
from linkfinger.pipeline.report.part_figures import pictures_section
from linkfinger.pipeline.report.parts import parts_section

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


def build_sections(config: Config, out: Path, tick=lambda: None) -> list[Section]:
    """Every section, in reading order; later sections reuse what earlier ones computed.

    The continuum verification (the slowest part) runs in a second process while the other
    sections are built. ``tick`` is called after each section (progress).
    """
    def step(section):
        tick()
        return section

    fea = step(fea_section(config))
    worst = fea.data["sweep"]["worst_pose"]
    pose = (worst["CD"], worst["DG"])
    # spawn, not fork: the parent may already run MKL/OpenMP threads (PARDISO), which a fork copies
    # half-initialised
    with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
        verified = pool.submit(verification, config, pose)
        sections = [
            step(parameters_section(config)),
            step(kinematics_section(config)),
            step(parts_section(config, out)),
            step(pictures_section(config)),
            fea,
        ]
        kt = hole_kt_factors(config, pose)
        verified = verified.result()
    for name, data in verified["fields"].items():
        write_atomic(out / "fields" / name, data)
    return sections + [step(convergence_section(config, pose=pose, verified=verified, kt=kt))]


def write_report(config: Config, out: str | Path, progress: bool = True) -> dict:
    """Write report.html, report.md, report.json, figures/ and parts/ under ``out``; return the JSON."""
    out = prepare_directory(out)
    with progress_bar("report sections", 6, quiet=not progress) as tick:
        sections = build_sections(config, out, tick)
    prov = provenance(config)
    document = {
        "schema_version": SCHEMA_VERSION,
        "provenance": prov,
        "sections": {s.key: {"title": s.title, "passed": s.passed, "reasons": s.reasons, **s.data} for s in sections},
    }
    for section in sections:
        for name, png in section.figures.items():
            write_atomic(out / "figures" / name, png)
    md = ["# linkfinger report", "", f"linkfinger {prov['linkfinger_version']}, parameters {prov['parameters_hash']}, {prov['date']}", ""]
    for section in sections:
        md += [f"## {section.title}", "", section.markdown, ""]
    write_atomic(out / "report.md", "\n".join(md))
    write_atomic(out / "report.json", json.dumps(json_safe(document), indent=2, allow_nan=False))
    write_atomic(out / "report.html", render_html(sections, prov))
    return document
