"""The pieces a report is made of: each analysis contributes one Section."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Section:
    """One report section: Markdown text, machine-readable data and PNG figures (name -> bytes)."""

    key: str
    title: str
    markdown: str
    data: dict
    figures: dict[str, bytes] = field(default_factory=dict)
    passed: bool | None = None  # None: the section makes no pass/fail claim
    reasons: list[str] = field(default_factory=list)


def markdown_table(headers: list[str], rows: list[list], floatfmt: str = ".3f") -> str:
    def cell(value):
        if isinstance(value, float):
            return format(value, floatfmt)
        return str(value)

    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def text_table(headers: list[str], rows: list[list], floatfmt: str = ".3f") -> str:
    """A fixed-width table for the terminal."""
    cells = [[format(v, floatfmt) if isinstance(v, float) else str(v) for v in row] for row in rows]
    widths = [max(len(h), *(len(r[i]) for r in cells)) if cells else len(h) for i, h in enumerate(headers)]
    line = "  ".join(h.rjust(w) for h, w in zip(headers, widths))
    out = [line, "  ".join("-" * w for w in widths)]
    out += ["  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in cells]
    return "\n".join(out)
