"""report.html from real sections: every heading and figure there (figures byte-for-byte, read back
with the standard library's HTML parser), nothing remote, no script, user text escaped, the
verdict read from the sections, and a headless Chromium that opens it without console output."""

from __future__ import annotations

import base64
import io
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.report.document import build_sections, parameters_section, provenance
from linkfinger.pipeline.report.html import render_html, verdict_from_sections
from linkfinger.pipeline.report.model import Section, markdown_table
from linkfinger.pipeline.verdict import evaluate

DATA_PNG = "data:image/png;base64,"
CHROMIUM = shutil.which("chromium")
ONE_PIXEL_PNG = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg==")


class Page(HTMLParser):
    """Every start tag with its attributes, the text under each heading, and all text."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.tags, self.headings, self.text, self._open = [], [], [], []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        if re.fullmatch(r"h[1-6]", tag):
            self._open.append([tag, dict(attrs).get("id"), ""])

    def handle_endtag(self, tag):
        if self._open and self._open[-1][0] == tag:
            self.headings.append(tuple(self._open.pop()))

    def handle_data(self, data):
        self.text.append(data)
        for entry in self._open:
            entry[2] += data

    def all(self, tag):
        return [attrs for name, attrs in self.tags if name == tag]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    config = load_config()
    out = tmp_path_factory.mktemp("report")
    sections, verdict = build_sections(config, out)
    text = render_html(sections, provenance(config), verdict.to_dict())
    path = out / "report.html"
    path.write_text(text, encoding="utf-8")
    return {"sections": sections, "verdict": verdict, "html": text, "path": path, "page": Page(text),
            "config": config}


def test_every_section_heading_and_contents_entry(report):
    page = report["page"]
    h2 = {hid: text for tag, hid, text in page.headings if tag == "h2" and hid}
    links = [a["href"] for a in page.all("a")]
    for section in report["sections"]:
        matches = [hid for hid, text in h2.items() if text.split("PASS")[0].split("FAIL")[0].strip() == section.title]
        assert len(matches) == 1, section.title
        assert f"#{matches[0]}" in links
    assert len(h2) == len(report["sections"])
    # besides the sections only the verdict and the contents are h2: Markdown headings sit below
    assert len([t for t, _, _ in page.headings if t == "h2"]) == len(report["sections"]) + 2
    assert [t for t, _, _ in page.headings].count("h1") == 1
    for section in report["sections"]:
        sub = [line.lstrip("#").strip() for line in section.markdown.splitlines() if re.match(r"#{1,6} ", line)]
        found = re.findall(r"<h[3-6]>(.*?)</h[3-6]>", _section_html(report["html"], section.title))
        assert found == [_escaped(t) for t in sub], section.key


def test_every_figure_is_embedded_byte_for_byte(report):
    figures = [png for s in report["sections"] for png in s.figures.values()]
    assert len(figures) >= 6
    sources = [img["src"] for img in report["page"].all("img")]
    assert report["html"].count(f'<img src="{DATA_PNG}') == len(figures) == len(sources)
    embedded = sorted(base64.b64decode(src[len(DATA_PNG):]) for src in sources)
    assert embedded == sorted(figures)


def test_tables_keep_every_markdown_row(report):
    for section in report["sections"]:
        lines = [line for line in section.markdown.splitlines() if line.startswith("|")]
        rows = [line for line in lines if not re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", line)]
        html = _section_html(report["html"], section.title)
        assert html.count("<tr") == len(rows), section.key


def test_nothing_remote_and_no_script(report):
    text = report["html"]
    assert "<script" not in text.lower()
    for name, attrs in report["page"].tags:
        assert name not in ("script", "link", "iframe", "object", "embed")
        for key, value in attrs.items():
            assert not key.startswith("on"), (name, key)
            if key in ("src", "href") and value:
                assert value.startswith(("#", DATA_PNG)), (name, key, value[:60])
    assert not re.search(r"(src|href)\s*=\s*[\"']?\s*(https?:)?//", text, re.I)
    assert not re.search(r"url\(|@import", text, re.I)


def test_provenance_and_verdict_from_the_sections(report):
    prov_text = re.sub(r"\s+", " ", "".join(report["page"].text))
    prov = provenance(report["config"])
    assert prov["parameters_hash"] in prov_text and prov["linkfinger_version"] in prov_text
    for dist, version in prov["dependencies"].items():
        assert f"{dist} {version}" in prov_text
    verdict = verdict_from_sections(report["sections"])
    claims = [s.passed for s in report["sections"] if s.passed is not None]
    assert verdict["passed"] == all(claims)
    fea = next(s for s in report["sections"] if s.key == "fea")
    assert verdict["fos"] == fea.data["gate_fos"] and verdict["min_fos"] == fea.data["min_fos"]
    assert verdict["passed"] == report["verdict"].passed
    box = re.search(r'<section class="verdict (\w+)".*?</section>', report["html"], re.S)
    assert box.group(1) == ("pass" if verdict["passed"] else "fail")
    assert ("Not ready to print" in box.group(0)) == (not verdict["passed"])


def test_the_report_shows_the_verdict_check_decides(report):
    """One verdict: what `linkfinger check` decides (computed afresh) is what the report shows."""
    gate = evaluate(report["config"])
    assert gate.to_dict() == report["verdict"].to_dict()
    box = re.search(r'<section class="verdict (\w+)".*?</section>', report["html"], re.S)
    assert box.group(1) == ("pass" if gate.passed else "fail")
    fea = next(s for s in report["sections"] if s.key == "fea")
    assert fea.data["verdict"] == gate.to_dict() and fea.data["gate_fos"] == gate.fos
    for section in report["sections"]:
        for reason in section.reasons:
            assert _escaped(reason) in box.group(0)


def test_fos_just_below_the_limit_does_not_print_as_the_limit():
    fea = Section("fea", "FEA", "x", {"sweep": {"worst_fos": 1.9984}, "min_fos": 2.0}, {}, False, ["low FoS"])
    text = render_html([fea], {"parameters_hash": "h"})
    assert '<div class="tile-value">1.998</div>' in text
    passing = Section("fea", "FEA", "x", {"sweep": {"worst_fos": 2.004}, "min_fos": 2.0}, {}, True, [])
    text = render_html([passing], {"parameters_hash": "h"})
    assert '<div class="tile-value">2.00</div>' in text and "Ready to print" in text
    gate = render_html([passing], {}, {"passed": False, "reasons": ["gate says no"]})
    assert "Not ready to print" in gate and "gate says no" in gate


def test_changed_parameters_are_highlighted():
    config = load_config(overrides=["loads.tip_N=25", "material.name=PETG"])
    section = parameters_section(config)
    page = Page(render_html([section], provenance(config)))
    rows = re.findall(r'<tr class="changed">\s*<td[^>]*>([^<]+)</td>', render_html([section], {}))
    assert sorted(rows) == sorted(section.data["changed"]) == ["loads.tip_N", "material.name"]
    strong = " ".join(page.text)
    assert "2 parameter(s) differ from the defaults" in strong and "(default 20.0)" in strong


def test_user_text_is_escaped_and_remote_links_are_not_followed():
    nasty = '<script>alert("x")</script>'
    section = Section(
        "x<y", f"Title {nasty}",
        f"Text {nasty} <img src=x onerror=alert(1)> [site](https://example.org/a) "
        f"![remote](https://example.org/p.png) ![gone](figures/none.png) [ok](#figures)\n\n"
        + markdown_table(["name", "value"], [["label", nasty], ["quote", '"&\'']]),
        {"changed": {"label": {"value": nasty, "default": ""}}},
        {"shown.png": ONE_PIXEL_PNG}, False, [nasty],
    )
    text = render_html([section], {"linkfinger_version": nasty, "dependencies": {"a<b": nasty}})
    page = Page(text)
    assert not page.all("script") and "<script" not in text
    assert all(not k.startswith("on") for _, attrs in page.tags for k in attrs)
    assert [a["href"] for a in page.all("a")] == ["#sec-x-y", "#figures"]  # contents, then the text
    assert "https://example.org/a" in " ".join(page.text)  # shown as text, not linked
    assert len(page.all("img")) == 1  # the unreferenced figure, appended; remote and missing refused
    assert text.count("figure not available") == 2
    assert " ".join(page.text).count(nasty) >= 5  # the text survives, as text


def test_sections_sharing_a_key_get_their_own_anchor():
    text = render_html([Section("a", "First", "", {}), Section("a", "Second", "", {})], {})
    assert '<h2 id="sec-a">First' in text and '<h2 id="sec-a-2">Second' in text
    assert '<a href="#sec-a">First</a>' in text and '<a href="#sec-a-2">Second</a>' in text


def test_bad_input_is_refused_clearly():
    with pytest.raises(ValueError, match=r"section 's' figure 'f.png': not a PNG or JPEG image"):
        render_html([Section("s", "S", "", {}, {"f.png": b"GIF89a..."})], {})
    with pytest.raises(TypeError, match=r"section 's' figure 'f.png': expected PNG or JPEG bytes, got str"):
        render_html([Section("s", "S", "", {}, {"f.png": "not bytes"})], {})
    with pytest.raises(TypeError, match=r"provenance: expected a dict, got list"):
        render_html([], [])
    with pytest.raises(TypeError, match=r"verdict: expected a dict or None, got bool"):
        render_html([], {}, True)


def _chromium(args: list[str], page: Path, profile: Path) -> subprocess.CompletedProcess:
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0", *args, page.as_uri()]
    return subprocess.run(command, capture_output=True, text=True, timeout=60, check=True)


def _page_errors(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if "Uncaught" in line or ":CONSOLE" in line]


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not on PATH (Debian package 'chromium')")
def test_chromium_opens_the_page_without_console_output(report, tmp_path):
    # the detector first: a page that throws must be caught, or silence below means nothing
    control = tmp_path / "control.html"
    control.write_text('<!DOCTYPE html><html><body><script>throw new Error("kaput")</script></body></html>')
    assert any("kaput" in line for line in _page_errors(_chromium(["--dump-dom"], control, tmp_path / "p0").stderr))

    run = _chromium(["--dump-dom"], report["path"], tmp_path / "p1")
    assert _page_errors(run.stderr) == []
    dom = Page(run.stdout)
    titles = " ".join(text for tag, _, text in dom.headings if tag == "h2")
    for section in report["sections"]:
        assert section.title in titles
    assert len(dom.all("img")) == sum(len(s.figures) for s in report["sections"])

    shot = tmp_path / "shot.png"
    _chromium(["--window-size=1200,900", f"--screenshot={shot}"], report["path"], tmp_path / "p2")
    pixels = np.asarray(Image.open(io.BytesIO(shot.read_bytes())).convert("RGB"), dtype=int)
    verdict = verdict_from_sections(report["sections"])["passed"]
    tint = np.array([0xE6, 0xF4, 0xEA]) if verdict else np.array([0xFD, 0xEC, 0xEA])
    assert (np.abs(pixels - tint).sum(axis=-1) <= 3).mean() > 0.02  # the verdict box, styled


def _section_html(text: str, title: str) -> str:
    start = re.search(rf'<h2 id="[^"]+">{re.escape(_escaped(title))}', text).start()
    end = text.find('<section class="report-section"', start)
    return text[start:end if end > 0 else len(text)]


def _escaped(text: str) -> str:
    import html

    return html.escape(text, quote=True)


def test_the_report_opens_with_the_failure_mode_table(report):
    """The first section after the verdict box is every failure mode, most critical first, in a
    designer's words, with the FoS the gate takes (the minimum)."""
    first = report["sections"][0]
    assert first.key == "modes"
    modes = first.data["modes"]
    assert [m["fos"] for m in modes] == sorted(m["fos"] for m in modes)
    assert modes[0]["fos"] == pytest.approx(report["verdict"].fos)
    for m in modes[:5]:  # each row of the table is in the page, most critical first
        assert _escaped(m["location"]) in report["html"]
    html = report["html"]
    assert html.index(">Failure modes<") < html.index(f">{_escaped(report['sections'][1].title)}<")


# Added to the test's own copy of the page only (the report has no script): after layout, every
# element whose box reaches past the window's right edge (or left of 0), with the right edge of the
# nearest ancestor that clips or scrolls it, and every table box that scrolls sideways.
_MEASURE = """<script>
window.addEventListener("load", () => {
  const W = document.documentElement.clientWidth, wide = [], scrolling = [];
  for (const el of document.body.querySelectorAll("*")) {
    const r = el.getBoundingClientRect();
    if ((r.width === 0 && r.height === 0) || (r.right <= W + 0.5 && r.left >= -0.5)) continue;
    let box = null;
    for (let p = el.parentElement; p && p !== document.body; p = p.parentElement) {
      if (getComputedStyle(p).overflowX !== "visible") { box = p.getBoundingClientRect().right; break; }
    }
    wide.push({tag: el.tagName, cls: String(el.className), right: r.right, box: box,
               text: (el.textContent || "").trim().slice(0, 40)});
  }
  for (const el of document.querySelectorAll(".table-wrap")) {
    if (el.scrollWidth > el.clientWidth + 1) scrolling.push((el.textContent || "").trim().slice(0, 60));
  }
  const pre = document.createElement("pre");
  pre.id = "overflow-report";
  pre.textContent = JSON.stringify({width: W, scrollWidth: document.documentElement.scrollWidth,
                                    wide: wide, scrolling: scrolling});
  document.body.appendChild(pre);
});
</script>"""


def _overflow(page_text: str, width: int, tmp_path: Path, name: str) -> dict:
    import html
    import json

    page = tmp_path / f"{name}.html"
    page.write_text(page_text.replace("</body>", _MEASURE + "</body>"), encoding="utf-8")
    run = _chromium([f"--window-size={width},900", "--dump-dom"], page, tmp_path / f"profile-{name}")
    found = re.search(r'<pre id="overflow-report">(.*?)</pre>', run.stdout, re.S)
    assert found, run.stderr[-2000:]
    return json.loads(html.unescape(found.group(1)))


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not on PATH (Debian package 'chromium')")
def test_no_element_is_wider_than_the_page(report, tmp_path):
    """At 1200 and 800 px (the stylesheet narrows its padding below 900) nothing reaches past the
    window and no table scrolls sideways: every table fits. At 600 px the page still does not scroll
    sideways: a table too wide for it scrolls inside its own box, and that box fits."""
    control = _overflow('<!DOCTYPE html><html><body><div style="width:3000px">wide</div>'
                        '<div class="table-wrap" style="overflow-x:auto"><table><tr><td style="min-width:2000px">'
                        "x</td></tr></table></div></body></html>", 1200, tmp_path, "control")
    assert control["scrollWidth"] > control["width"] and any(w["tag"] == "DIV" for w in control["wide"])
    assert control["scrolling"]  # the detector sees both kinds

    for width in (1200, 800):
        fits = _overflow(report["html"], width, tmp_path, f"w{width}")
        assert fits["scrollWidth"] <= fits["width"], (width, fits["scrollWidth"])
        assert fits["wide"] == [], (width, fits["wide"][:5])
        assert fits["scrolling"] == [], (width, fits["scrolling"])

    narrow = _overflow(report["html"], 600, tmp_path, "w600")
    assert narrow["scrollWidth"] <= narrow["width"], narrow["scrollWidth"]
    loose = [w for w in narrow["wide"] if w["box"] is None or w["box"] > narrow["width"] + 0.5]
    assert loose == [], loose[:5]
