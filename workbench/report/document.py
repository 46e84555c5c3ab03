"""A report as a list of blocks, written once as Markdown (figures as files beside it) and once
as self-contained HTML (figures as base64 data URIs). Text may hold `inline code` in backticks
and [links](other/index.md)."""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass
from pathlib import Path

FIGURE_DIR = "figures"


@dataclass(frozen=True)
class Heading:
    text: str
    level: int = 2


@dataclass(frozen=True)
class Para:
    text: str


@dataclass(frozen=True)
class Table:
    columns: list[str]
    rows: list[list[str]]


@dataclass(frozen=True)
class Figure:
    name: str  # file name under figures/, e.g. demo_000_wrench.png
    png: bytes
    caption: str


Block = Heading | Para | Table | Figure


def _inline_html(text: str) -> str:
    """`code` and [links](page.md); a link to a Markdown page points at its HTML twin."""
    out = re.sub(r"`([^`]*)`", r"<code>\1</code>", html.escape(str(text), quote=False))
    return re.sub(r"\[([^\]]*)\]\(([^)\s]*?)(\.md)?\)",
                  lambda m: f'<a href="{m[2]}{".html" if m[3] else ""}">{m[1]}</a>', out)


def _cell_md(text: str) -> str:
    return str(text).replace("|", r"\|").replace("\n", " ")


def to_markdown(blocks: list[Block]) -> str:
    out = []
    for b in blocks:
        if isinstance(b, Heading):
            out.append(f"{'#' * b.level} {b.text}")
        elif isinstance(b, Para):
            out.append(b.text)
        elif isinstance(b, Table):
            lines = ["| " + " | ".join(map(_cell_md, b.columns)) + " |", "|" + "---|" * len(b.columns)]
            lines += ["| " + " | ".join(map(_cell_md, row)) + " |" for row in b.rows]
            out.append("\n".join(lines))
        else:
            out.append(f"![{b.caption}]({FIGURE_DIR}/{b.name})")
    return "\n\n".join(out) + "\n"


_STYLE = """body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #ccc;padding:3px 8px;text-align:left}
th{background:#f3f3f3}code{background:#f3f3f3;padding:0 3px}figure{margin:1.5em 0}
img{max-width:100%}figcaption{color:#555;font-size:90%}"""


def to_html(blocks: list[Block]) -> str:
    title = next((b.text for b in blocks if isinstance(b, Heading)), "report")
    body = []
    for b in blocks:
        if isinstance(b, Heading):
            body.append(f"<h{b.level}>{_inline_html(b.text)}</h{b.level}>")
        elif isinstance(b, Para):
            body.append(f"<p>{_inline_html(b.text)}</p>")
        elif isinstance(b, Table):
            head = "".join(f"<th>{_inline_html(c)}</th>" for c in b.columns)
            rows = "".join("<tr>" + "".join(f"<td>{_inline_html(c)}</td>" for c in row) + "</tr>" for row in b.rows)
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        else:
            data = base64.b64encode(b.png).decode("ascii")
            cap = _inline_html(b.caption)
            body.append(f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(b.caption)}">'
                        f"<figcaption>{cap}</figcaption></figure>")
    return (f'<!doctype html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
            f"<style>{_STYLE}</style></head>\n<body>\n" + "\n".join(body) + "\n</body></html>\n")


def write(blocks: list[Block], out_dir: Path) -> tuple[Path, Path]:
    """index.md + figures/*.png and index.html in ``out_dir``; figures of an earlier report are replaced."""
    figures = out_dir / FIGURE_DIR
    figures.mkdir(parents=True, exist_ok=True)
    for old in figures.glob("*.png"):
        old.unlink()
    for b in blocks:
        if isinstance(b, Figure):
            (figures / b.name).write_bytes(b.png)
    md, page = out_dir / "index.md", out_dir / "index.html"
    md.write_text(to_markdown(blocks), encoding="utf-8")
    page.write_text(to_html(blocks), encoding="utf-8")
    return page, md
