"""The verdict box (``Verdict.box()``) as the opening of report.md and inside report.html's verdict
section; the terminal lines are ``verdict.box_lines``. All three read the same dict."""

from __future__ import annotations

import html
import math


def _fos(value) -> str:
    return "inf" if value is None or math.isinf(value) else f"{value:.2f}"


def _ready(value) -> str:
    return {True: "yes", False: "no", None: "not required"}[value]


def box_markdown(box: dict) -> str:
    """A blockquote: status and FoS, the governing mode, its pose, print readiness, what to change,
    and one line per failure."""
    g = box["governing"]
    lines = [f"> **{box['status']}: worst-case FoS {_fos(box['fos'])}, required {box['min_fos']:g}** "
             f"({box['ratio']:.2f} x the limit)", ">",
             f"> - **Governing mode:** {g['where'] if g else 'no mode carries load'}",
             f"> - **Worst pose:** {box['worst_pose']['text']}, the lowest of {box['poses']} poses over the stroke box",
             f"> - **Print-ready:** {_ready(box['print_ready'])}",
             f"> - **What to change:** {box['change']['text']}"]
    lines += [f">   - or: {other['text']}" for other in box["change"]["alternatives"]]
    if box["reasons"]:
        lines.append(f"> - **Failures ({len(box['reasons'])}):**")
        lines += [f">   - {reason}" for reason in box["reasons"]]
    return "\n".join(lines)


def box_html(box: dict) -> str:
    """The governing mode and what to change, for the HTML verdict section (its tiles and checks
    come from ``html._verdict_box``)."""
    esc = html.escape
    g = box["governing"]
    governing = (f"{esc(g['where'])}, at {esc(box['worst_pose']['text'])}" if g else "no mode carries load")
    others = "".join(f"<li>or: {esc(other['text'])}</li>" for other in box["change"]["alternatives"])
    return (f'<div class="changed-note verdict-governing"><strong>Governing mode:</strong> {governing}</div>'
            f'<div class="changed-note verdict-change"><strong>What to change:</strong> '
            f"{esc(box['change']['text'])}" + (f"<ul>{others}</ul>" if others else "") + "</div>")
