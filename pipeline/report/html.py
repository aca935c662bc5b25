"""The report as one self-contained HTML page: inline CSS, figures as base64 data URIs, no script.

Each section's Markdown is parsed with markdown-it-py (CommonMark plus tables, raw HTML off, so
every character from the Markdown or from user parameters comes out escaped). The token stream
is adjusted before rendering: section sub-headings are pushed below the section's own <h2>,
table rows of changed parameters get a highlight class, pass/fail and numeric cells get classes
for colour and alignment, an image that stands alone in a paragraph becomes a <figure> whose
source is the section's figure bytes, and links that would leave the page are shown as text.
"""

from __future__ import annotations

import base64
import html
import re

from markdown_it import MarkdownIt

from linkfinger.pipeline.report.stylesheet import STYLESHEET
from linkfinger.pipeline.report.verdict_box import box_html

_IMAGE_TYPES = {b"\x89PNG\r\n\x1a\n": "image/png", b"\xff\xd8\xff": "image/jpeg"}
_NUMBER = re.compile(r"^[-+−]?(\d[\d,]*\.?\d*|\.\d+)([eE][-+]?\d+)?%?$|^[-+]?inf$")
_SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:|^//")
_LONG_TABLE_ROWS = 16  # longer tables scroll inside a box on screen (in full when printed)
_VERDICT_TEXT = {True: ("PASS", "pass"), False: ("FAIL", "fail"), None: ("no verdict", "none")}
_PLACEHOLDERS = {"", "-", "—", "–", "n/a", "None", "nan"}
_CELL_CLASSES = {"yes": "good", "PASS": "good", "pass": "good", "NO": "bad", "FAIL": "bad", "fail": "bad"}


def verdict_from_sections(sections) -> dict:
    """The report's verdict, read from the sections.

    {"passed": all claims pass (None when no section makes one), "fos": worst-case safety factor
    or None, "min_fos": its limit or None, "print_ready": the parts section's verdict or None,
    "reasons": every failing section's reasons, "checks": [{"key", "title", "passed", "reasons"}]}.
    """
    checks = [{"key": s.key, "title": s.title, "passed": s.passed, "reasons": list(s.reasons)}
              for s in sections if s.passed is not None]
    by_key = {s.key: s for s in sections}
    fos = min_fos = print_ready = None
    fea = by_key.get("fea")
    if fea is not None:
        fos = fea.data.get("gate_fos", (fea.data.get("sweep") or {}).get("worst_fos"))
        min_fos = fea.data.get("min_fos")
    if "parts" in by_key:
        print_ready = by_key["parts"].passed
    claims = [c["passed"] for c in checks]
    return {
        "passed": all(claims) if claims else None,
        "fos": fos,
        "min_fos": min_fos,
        "print_ready": print_ready,
        "reasons": [r for c in checks if c["passed"] is False for r in c["reasons"]],
        "checks": checks,
    }


def render_html(sections, provenance: dict, verdict: dict | None = None) -> str:
    """The whole report as one HTML document (str).

    ``verdict`` defaults to ``verdict_from_sections(sections)``; keys given (e.g. the dict of
    ``Verdict.to_dict()``: passed, fos, min_fos, print_ready, reasons) override the derived ones, and
    its ``box`` (``Verdict.box()``) adds the governing mode and what to change.
    """
    if not isinstance(provenance, dict):
        raise TypeError(f"provenance: expected a dict, got {type(provenance).__name__}")
    derived = verdict_from_sections(sections)
    if verdict is not None:
        if not isinstance(verdict, dict):
            raise TypeError(f"verdict: expected a dict or None, got {type(verdict).__name__}")
        derived.update({k: v for k, v in verdict.items() if k in derived})
        if verdict.get("box") is not None:  # the box is what every output shows: its numbers win
            box = verdict["box"]
            derived.update(box=box, passed=box["passed"], fos=box["fos"], min_fos=box["min_fos"],
                           print_ready=box["print_ready"], reasons=box["reasons"])
    ids = _section_ids(sections)
    changed = next((s.data.get("changed") for s in sections if s.key == "parameters"), None) or {}
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>linkfinger report {_esc(provenance.get('parameters_hash', ''))}</title>",
        f"<style>{STYLESHEET}</style>",
        "</head>",
        "<body>",
        '<div class="page">',
        _masthead(provenance),
        _verdict_box(derived, changed),
        _contents(sections, ids),
        "<main>",
        *(_section_html(s, anchor) for s, anchor in zip(sections, ids)),
        "</main>",
        f'<footer>linkfinger {_esc(provenance.get("linkfinger_version"))} &middot; parameters '
        f'{_esc(provenance.get("parameters_hash"))} &middot; {_esc(provenance.get("date"))}</footer>',
        "</div>",
        "</body>",
        "</html>",
        "",
    ]
    return "\n".join(parts)


def _esc(value) -> str:
    return html.escape("unknown" if value is None else str(value), quote=True)


def _section_ids(sections) -> list[str]:
    """One unique anchor per section, in order (two sections may share a key)."""
    ids, taken = [], set()
    for section in sections:
        base = "sec-" + (re.sub(r"[^a-z0-9_-]+", "-", str(section.key).lower()).strip("-") or "section")
        anchor, n = base, 2
        while anchor in taken:
            anchor, n = f"{base}-{n}", n + 1
        taken.add(anchor)
        ids.append(anchor)
    return ids


def _badge(passed) -> str:
    text, css = _VERDICT_TEXT[passed]
    return f'<span class="badge {css}">{text}</span>'


def _masthead(provenance: dict) -> str:
    deps = provenance.get("dependencies") or {}
    dep_items = "".join(f"<li><span>{_esc(name)}</span> {_esc(version)}</li>" for name, version in deps.items())
    return (
        '<header class="masthead">'
        '<div class="kicker">Underactuated linkage prosthetic finger &middot; structural and print-readiness '
        'report</div>'
        "<h1>linkfinger report</h1>"
        '<dl class="provenance">'
        f"<div><dt>version</dt><dd>{_esc(provenance.get('linkfinger_version'))}</dd></div>"
        f"<div><dt>parameters hash</dt><dd><code>{_esc(provenance.get('parameters_hash'))}</code></dd></div>"
        f"<div><dt>date</dt><dd>{_esc(provenance.get('date'))}</dd></div>"
        "</dl>"
        f'<ul class="deps" aria-label="dependency versions">{dep_items}</ul>'
        "</header>"
    )


def _verdict_box(verdict: dict, changed: dict) -> str:
    passed = verdict.get("passed")
    headline = {True: "Ready to print", False: "Not ready to print", None: "No verdict"}[passed]
    tiles = [_fos_tile(verdict.get("fos"), verdict.get("min_fos")), _ready_tile(verdict.get("print_ready"))]
    rows = []
    for check in verdict.get("checks", []):
        reasons = "".join(f"<li>{_esc(r)}</li>" for r in check["reasons"])
        rows.append(f'<li class="check">{_badge(check["passed"])} <strong>{_esc(check["title"])}</strong>'
                    + (f'<ul class="reasons">{reasons}</ul>' if reasons else "") + "</li>")
    extra = [r for r in verdict.get("reasons", [])
             if not any(r in c["reasons"] for c in verdict.get("checks", []))]
    if extra:
        rows.append('<li class="check">' + _badge(False) + " <strong>gate</strong><ul class=\"reasons\">"
                    + "".join(f"<li>{_esc(r)}</li>" for r in extra) + "</ul></li>")
    if changed:
        items = "".join(f"<li><code>{_esc(name)}</code> = <strong>{_esc(entry.get('value'))}</strong> "
                        f"(default {_esc(entry.get('default'))})</li>" if isinstance(entry, dict)
                        else f"<li><code>{_esc(name)}</code></li>" for name, entry in changed.items())
        note = (f'<div class="changed-note"><strong>{len(changed)} parameter(s) differ from the defaults:'
                f'</strong><ul>{items}</ul></div>')
    else:
        note = '<div class="changed-note muted">All parameters are at their defaults.</div>'
    return (
        f'<section class="verdict {_VERDICT_TEXT[passed][1]}" aria-label="verdict">'
        f'<div class="verdict-head">{_badge(passed)}<h2 class="verdict-title">{headline}</h2></div>'
        f'<div class="tiles">{"".join(tiles)}</div>'
        + (box_html(verdict["box"]) if verdict.get("box") else "")
        + f'<ul class="checks">{"".join(rows)}</ul>{note}</section>'
    )


def _fos_tile(fos, min_fos) -> str:
    if fos is None:
        return ('<div class="tile none"><div class="tile-label">worst-case safety factor</div>'
                '<div class="tile-value">n/a</div></div>')
    ok = None if min_fos is None else fos >= min_fos
    limit = "" if min_fos is None else f'<div class="tile-sub">required &ge; {_esc(format(min_fos, "g"))}</div>'
    return (f'<div class="tile {_VERDICT_TEXT[ok][1]}"><div class="tile-label">worst-case safety factor</div>'
            f'<div class="tile-value">{_esc(_fos_text(fos, min_fos))}</div>{limit}</div>')


def _fos_text(fos: float, min_fos) -> str:
    """Two decimals, or as many more as it takes for a failing value not to print as the limit."""
    digits = 2
    while min_fos is not None and digits < 6 and (round(fos, digits) >= min_fos) != (fos >= min_fos):
        digits += 1
    return format(fos, f".{digits}f")


def _ready_tile(ready) -> str:
    value = {True: "yes", False: "no", None: "n/a"}[ready]
    return (f'<div class="tile {_VERDICT_TEXT[ready][1]}"><div class="tile-label">all parts print-ready</div>'
            f'<div class="tile-value">{value}</div></div>')


def _contents(sections, ids) -> str:
    items = "".join(f'<li><a href="#{anchor}">{_esc(s.title)}</a>'
                    + (f" {_badge(s.passed)}" if s.passed is not None else "") + "</li>"
                    for s, anchor in zip(sections, ids))
    return f'<nav class="toc" aria-label="contents"><h2>Contents</h2><ol>{items}</ol></nav>'


def _section_html(section, anchor: str) -> str:
    figures = dict(section.figures)
    for name, data in figures.items():
        _image_type(section.key, name, data)
    env = {"figures": figures, "used": set(), "section": section.key}
    highlight = set((section.data or {}).get("changed") or {})
    tokens = _MD.parse(section.markdown or "", env)
    _adjust(tokens, highlight)
    body = _MD.renderer.render(tokens, _MD.options, env)
    unused = [name for name in figures if name not in env["used"]]
    body += "".join(_figure(section.key, name, figures[name], name) for name in unused)
    badge = f" {_badge(section.passed)}" if section.passed is not None else ""
    return (f'<section class="report-section">'
            f'<h2 id="{anchor}">{_esc(section.title)}{badge}</h2>{body}</section>')


def _adjust(tokens, highlight: set) -> None:
    """Heading levels, table classes and stand-alone images, in place."""
    for index, token in enumerate(tokens):
        if token.type in ("heading_open", "heading_close"):
            token.tag = f"h{min(6, max(3, int(token.tag[1])))}"
        elif token.type == "table_open":
            _classify_table(tokens, index, highlight)
        elif token.type == "paragraph_open" and index + 2 < len(tokens):
            inline = tokens[index + 1]
            children = [c for c in (inline.children or []) if not (c.type == "text" and not c.content.strip())]
            if len(children) == 1 and children[0].type == "image":
                token.hidden = tokens[index + 2].hidden = True
                children[0].meta["block"] = True


def _classify_table(tokens, start: int, highlight: set) -> None:
    """Rows whose first cell names a changed parameter, pass/fail cells, right-aligned number
    columns (every body cell a number or a placeholder), and whether the table is long."""
    rows, row = [], None
    for index in range(start + 1, len(tokens)):
        token = tokens[index]
        if token.type == "table_close":
            break
        if token.type == "tr_open":
            row = (token, [])
            rows.append(row)
        elif token.type in ("th_open", "td_open") and row is not None:
            row[1].append((token, tokens[index + 1].content.strip().replace("**", "")))
    body = [r for r in rows if r[1] and r[1][0][0].type == "td_open"]
    tokens[start].meta["long"] = len(body) > _LONG_TABLE_ROWS
    tokens[start].meta["narrow"] = max((len(r[1]) for r in rows), default=0) <= 2
    for tr, cells in body:
        if cells and cells[0][1] in highlight:
            tr.attrJoin("class", "changed")
        for cell, text in cells:
            if text in _CELL_CLASSES:
                cell.attrJoin("class", _CELL_CLASSES[text])
    columns = max((len(r[1]) for r in rows), default=0)
    for column in range(columns):
        texts = [cells[column][1] for _, cells in body if column < len(cells)]
        numbers = [t for t in texts if t not in _PLACEHOLDERS]
        if numbers and all(_NUMBER.match(t) for t in numbers):
            for _, cells in rows:
                if column < len(cells):
                    cells[column][0].attrJoin("class", "num")


def _image_type(section_key, name, data) -> str:
    if not isinstance(data, (bytes, bytearray)):
        raise TypeError(f"section '{section_key}' figure '{name}': expected PNG or JPEG bytes, "
                        f"got {type(data).__name__}")
    for signature, mime in _IMAGE_TYPES.items():
        if bytes(data[: len(signature)]) == signature:
            return mime
    raise ValueError(f"section '{section_key}' figure '{name}': not a PNG or JPEG image "
                     f"(starts with {bytes(data[:8])!r})")


def _data_uri(section_key, name, data) -> str:
    return f"data:{_image_type(section_key, name, data)};base64,{base64.b64encode(bytes(data)).decode('ascii')}"


def _figure(section_key, name, data, caption) -> str:
    return (f'<figure><img src="{_data_uri(section_key, name, data)}" alt="{_esc(caption)}">'
            f"<figcaption>{_esc(caption)}</figcaption></figure>")


def _render_image(self, tokens, idx, options, env) -> str:
    token = tokens[idx]
    alt = self.renderInlineAsText(token.children or [], options, env)
    src = token.attrGet("src") or ""
    name = src.split("/")[-1] if not _SCHEME.match(src) else None
    figures = env["figures"]
    if name is None or name not in figures:
        return f'<span class="missing-figure">[figure not available: {_esc(src)}]</span>'
    env["used"].add(name)
    if token.meta.get("block"):
        return _figure(env["section"], name, figures[name], alt)
    return f'<img class="inline" src="{_data_uri(env["section"], name, figures[name])}" alt="{_esc(alt)}">'


def _render_link_open(self, tokens, idx, options, env) -> str:
    href = tokens[idx].attrGet("href") or ""
    if _SCHEME.match(href):  # a page that opens offline links nowhere outside itself
        env.setdefault("links", []).append(href)
        return '<span class="ext-link">'
    env.setdefault("links", []).append(None)
    return self.renderToken(tokens, idx, options, env)


def _render_link_close(self, tokens, idx, options, env) -> str:
    href = env["links"].pop()
    if href is not None:
        return f"</span> (<code>{_esc(href)}</code>)"
    return self.renderToken(tokens, idx, options, env)


def _render_table_open(self, tokens, idx, options, env) -> str:
    css = " ".join(["table-wrap"] + [name for name in ("long", "narrow") if tokens[idx].meta.get(name)])
    return f'<div class="{css}">' + self.renderToken(tokens, idx, options, env)


def _render_table_close(self, tokens, idx, options, env) -> str:
    return self.renderToken(tokens, idx, options, env) + "</div>\n"


def _markdown() -> MarkdownIt:
    md = MarkdownIt("commonmark", {"html": False, "linkify": False, "typographer": False}).enable("table")
    for rule, func in (("image", _render_image), ("link_open", _render_link_open),
                       ("link_close", _render_link_close), ("table_open", _render_table_open),
                       ("table_close", _render_table_close)):
        md.add_render_rule(rule, func)
    return md


_MD = _markdown()

# System fonts only: the page must look right offline, with nothing fetched.
