"""The demo's self-contained HTML report (reporting/html_report.py): the Markdown report's
table and verdicts as HTML, figures and video embedded as data URIs that decode back."""

from __future__ import annotations

import base64
import re

import pytest

from terrain_speed.reporting import html_report, report

ROWS = [
    {"mu": 0.09, "variant": "walls", "delta_m": 1.0, "planner": "adaptive", "speed_mps": None,
     "success": True, "time_s": 61.25, "max_deviation_m": 0.41, "replans": 1,
     "path_taken": "around_b", "abort_reason": ""},
    {"mu": 0.09, "variant": "walls", "delta_m": 1.0, "planner": "constant_2.0", "speed_mps": 2.0,
     "success": False, "time_s": 9.5, "max_deviation_m": 1.3, "replans": 0,
     "path_taken": "main", "abort_reason": "wall contact <at 9.5 s>"},
]  # fmt: skip
PNG = bytes.fromhex("89504e470d0a1a0a") + b"\x00" * 24  # the PNG signature, then filler
MP4 = b"\x00\x00\x00\x18ftypisom" + bytes(range(256))


@pytest.fixture
def written(tmp_path):
    md = "# Case study (section VI)\n\n" + report.markdown_table(ROWS) + "\n## Verdicts\n\n"
    md += "".join(f"- {v}\n" for v in report.verdicts(ROWS))
    (tmp_path / "results.md").write_text(md)
    (tmp_path / "fig10_speed_map.png").write_bytes(PNG)
    (tmp_path / "run.mp4").write_bytes(MP4)
    path = html_report.write_html_report(
        tmp_path / "report.html",
        tmp_path / "results.md",
        [tmp_path / "fig10_speed_map.png"],
        ("adaptive on mu = 0.09", tmp_path / "run.mp4"),
    )
    return path.read_text()


def _uris(page: str, tag: str, mime: str) -> list[bytes]:
    found = re.findall(rf'<{tag}[^>]*src="data:{mime};base64,([A-Za-z0-9+/=]+)"', page)
    return [base64.b64decode(b, validate=True) for b in found]


def test_table_rows_are_the_markdown_rows(written):
    rows = re.findall(r"<tr>(.*?)</tr>", written)
    assert len(rows) == 1 + len(ROWS)  # the header and one per cell
    cells = [re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", r) for r in rows]
    assert cells[0][:4] == ["mu", "variant", "delta (m)", "planner"]
    assert cells[1][3:8] == ["adaptive", "-", "yes", "61.2", "0.41"]
    assert cells[2][3] == "constant_2.0" and cells[2][-1] == "wall contact &lt;at 9.5 s&gt;"
    assert '<td class="r">0.09</td>' in written  # numbers right-aligned as in the Markdown


def test_verdicts_and_headings_become_html(written):
    assert "<h1>Case study (section VI)</h1>" in written and "<h2>Verdicts</h2>" in written
    items = re.findall(r"<li>(.*?)</li>", written)
    assert items == report.verdicts(ROWS)


def test_figures_and_video_are_embedded(written):
    (png,) = _uris(written, "img", "image/png")
    assert png == PNG and png.startswith(b"\x89PNG")
    (mp4,) = _uris(written, "video", "video/mp4")
    assert mp4 == MP4
    assert "<figcaption>fig10 speed map</figcaption>" in written
    assert "<figcaption>adaptive on mu = 0.09</figcaption>" in written
    assert 'src="http' not in written and "href=" not in written  # nothing outside the file


def test_without_video_or_figures_the_page_still_has_the_table():
    page = html_report.html_report(report.markdown_table(ROWS), [], None)
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert "<video" not in page and "<img" not in page
    assert page.count("<tr>") == 1 + len(ROWS)


def test_markdown_paragraphs_and_code_spans():
    out = html_report.markdown_to_html("Some `run --video` text\nsplit **here**.\n\n- a & b\n")
    assert out == (
        "<p>Some <code>run --video</code> text split <strong>here</strong>.</p>\n"
        "<ul>\n<li>a &amp; b</li>\n</ul>"
    )
