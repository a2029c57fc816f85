"""The demo's report as one self-contained HTML file: the Markdown report's content (headings,
tables, lists) as HTML, every figure as a base64 PNG and the run's video as a base64 mp4, so
the file can be mailed or opened anywhere with nothing beside it.

The Markdown is the source: the page renders results.md's own lines (the subset
`report.write_report` writes: headings, pipe tables, bullet lists, paragraphs), so the two
reports cannot disagree.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from pathlib import Path

from terrain_speed.artifacts import write_atomic

_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em;
       color: #222; }
table { border-collapse: collapse; font-size: 0.85em; margin: 1em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; }
th { background: #f0f0f0; }
tr:nth-child(even) td { background: #fafafa; }
td.r, th.r { text-align: right; }
figure { margin: 1.5em 0; }
img, video { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #555; }
"""


def data_uri(data: bytes, mime: str) -> str:
    """Returns `data` as a data: URI (base64) of the given MIME type."""
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _inline(text: str) -> str:
    """Returns one line of Markdown text as HTML: escaped, `code` and **bold** spans."""
    out = html.escape(text, quote=False)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)


def _cells(line: str) -> list[str]:
    """Returns the cells of a pipe-table line ('| a | b |')."""
    body = line.strip().removeprefix("|").removesuffix("|")
    return [c.strip() for c in re.split(r"(?<!\\)\|", body)]


def _table(lines: list[str]) -> str:
    """Returns a Markdown pipe table (header, alignment row, body) as an HTML table."""
    head, rule, body = _cells(lines[0]), _cells(lines[1]), [_cells(x) for x in lines[2:]]
    right = [c.endswith(":") and not c.startswith(":") for c in rule]

    def row(cells: list[str], tag: str) -> str:
        aligned = [' class="r"' if k < len(right) and right[k] else "" for k in range(len(cells))]
        tds = "".join(
            f"<{tag}{a}>{_inline(c)}</{tag}>" for a, c in zip(aligned, cells, strict=True)
        )
        return f"<tr>{tds}</tr>"

    rows = "\n".join(row(cells, "td") for cells in body)
    return f"<table>\n<thead>{row(head, 'th')}</thead>\n<tbody>\n{rows}\n</tbody>\n</table>"


def markdown_to_html(markdown: str) -> str:
    """Returns the report's Markdown (headings, pipe tables, '- ' lists, paragraphs) as HTML."""
    blocks: list[str] = []
    lines = markdown.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
        elif m := re.match(r"^(#{1,6})\s+(.*)$", line):
            level = len(m.group(1))
            blocks.append(f"<h{level}>{_inline(m.group(2))}</h{level}>")
            i += 1
        elif line.lstrip().startswith("|"):
            j = i
            while j < len(lines) and lines[j].lstrip().startswith("|"):
                j += 1
            blocks.append(_table(lines[i:j]))
            i = j
        elif line.lstrip().startswith("- "):
            items = []
            while i < len(lines) and lines[i].lstrip().startswith("- "):
                items.append(f"<li>{_inline(lines[i].lstrip()[2:])}</li>")
                i += 1
            blocks.append("<ul>\n" + "\n".join(items) + "\n</ul>")
        else:
            para = []
            while i < len(lines) and lines[i].strip() and not re.match(r"^(#|\||- )", lines[i]):
                para.append(_inline(lines[i].strip()))
                i += 1
            blocks.append(f"<p>{' '.join(para)}</p>")
    return "\n".join(blocks)


def html_report(
    markdown: str,
    figures: Sequence[tuple[str, bytes]],
    video: tuple[str, bytes] | None = None,
    title: str = "Case study",
) -> str:
    """Returns the whole page: the Markdown's content, then the video (caption, mp4 bytes)
    and the figures (caption, PNG bytes), all embedded."""
    parts = [markdown_to_html(markdown)]
    if video is not None:
        caption, mp4 = video
        parts.append(
            "<h2>Video</h2>\n<figure>"
            f'<video controls muted loop playsinline src="{data_uri(mp4, "video/mp4")}"></video>'
            f"<figcaption>{_inline(caption)}</figcaption></figure>"
        )
    if figures:
        parts.append("<h2>Figures</h2>")
    for caption, png in figures:
        parts.append(
            f'<figure><img alt="{html.escape(caption)}" src="{data_uri(png, "image/png")}">'
            f"<figcaption>{_inline(caption)}</figcaption></figure>"
        )
    body = "\n".join(parts)
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n"
        f"<body>\n{body}\n</body>\n</html>\n"
    )


def write_html_report(
    path: Path,
    markdown_path: Path,
    figure_paths: Sequence[Path],
    video: tuple[str, Path] | None = None,
) -> Path:
    """Writes the self-contained HTML report of a Markdown report, its figures (PNG files,
    captioned by name) and its video (caption, mp4 file); returns its path."""
    figures = [(p.stem.replace("_", " "), Path(p).read_bytes()) for p in figure_paths]
    clip = None if video is None else (video[0], Path(video[1]).read_bytes())
    page = html_report(Path(markdown_path).read_text(), figures, clip)
    write_atomic(Path(path), page.encode())
    return Path(path)


__all__ = ["data_uri", "html_report", "markdown_to_html", "write_html_report"]
