"""``report.html``: a run folder's summary, tables, figures, replays, config and vehicle in one page.

The page is written from the Markdown the run already produces (octospar's own subset:
headings, tables, lists, images, inline code and bold), so the two never disagree. Figures and
replays are linked relative to the folder, so the page opens offline wherever the folder goes.
"""

from __future__ import annotations

import html
import re
from pathlib import Path

_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: right; }
th { background: #f2f4f7; }
td:first-child, th:first-child { text-align: left; }
img { max-width: 100%; border: 1px solid #eee; }
pre { background: #f6f8fa; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
code { background: #f6f8fa; padding: 0 0.2em; }
.flight { display: grid; grid-template-columns: repeat(3, 1fr); gap: 0.5em; }
"""


def _inline(text: str) -> str:
    """Escape, then the inline marks: `code`, **bold**, [text](link)."""
    parts = re.split(r"(`[^`]*`)", text)
    out = []
    for part in parts:
        if part.startswith("`") and part.endswith("`") and len(part) > 1:
            out.append(f"<code>{html.escape(part[1:-1])}</code>")
            continue
        s = html.escape(part)
        s = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", s)
        s = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', s)
        out.append(s)
    return "".join(out)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def markdown_to_html(text: str) -> str:
    """HTML of octospar's Markdown (headings, tables, lists, images, paragraphs, inline marks)."""
    lines, out, i = text.splitlines(), [], 0
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
        elif m := re.match(r"^(#{1,6})\s+(.*)", line):
            n = len(m.group(1))
            out.append(f"<h{n}>{_inline(m.group(2))}</h{n}>")
            i += 1
        elif m := re.match(r"^!\[([^\]]*)\]\(([^)]+)\)\s*$", line):
            out.append(f'<p><img src="{html.escape(m.group(2))}" alt="{html.escape(m.group(1))}" loading="lazy"></p>')
            i += 1
        elif line.startswith("|") and i + 1 < len(lines) and re.match(r"^\|[\s:|-]+\|$", lines[i + 1].strip()):
            head = "".join(f"<th>{_inline(c)}</th>" for c in _cells(line))
            i += 2
            body = []
            while i < len(lines) and lines[i].startswith("|"):
                body.append("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in _cells(lines[i])) + "</tr>")
                i += 1
            out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>")
        elif re.match(r"^\s*[-*]\s+", line):
            items = []
            while i < len(lines) and re.match(r"^\s*[-*]\s+", lines[i]):
                item = re.sub(r"^\s*[-*]\s+", "", lines[i])
                items.append(f"<li>{_inline(item)}</li>")
                i += 1
            out.append(f"<ul>{''.join(items)}</ul>")
        else:
            para = []
            while i < len(lines) and lines[i].strip() and not re.match(r"^(#|\||!\[|\s*[-*]\s)", lines[i]):
                para.append(lines[i])
                i += 1
            out.append(f"<p>{_inline(' '.join(para))}</p>")
    return "\n".join(out)


def flight_section(folder: Path, flight_dirs: list[Path]) -> str:
    """HTML of each flight: its replay link, figures and files, relative to ``folder``."""
    parts = ["<h2>Flights</h2>"]
    for d in flight_dirs:
        rel = d.relative_to(folder).as_posix()
        links = [f'<a href="{rel}/{n}">{n}</a>' for n in ("replay.html", "metrics.json", "config.yaml", "vehicle.json")
                 if (d / n).is_file()]  # fmt: skip
        imgs = "".join(f'<a href="{rel}/{p.name}"><img src="{rel}/{p.name}" alt="{p.stem}" loading="lazy"></a>'
                       for p in sorted(d.glob("*.png")))  # fmt: skip
        parts.append(f"<h3>{html.escape(d.name)}</h3><p>{' · '.join(links)}</p><div class='flight'>{imgs}</div>")
    return "\n".join(parts)


def write_report(folder: Path, title: str, markdown: str, *, flight_dirs: list[Path] | None = None,
                 files: tuple[str, ...] = ("config.yaml", "vehicle.json")) -> Path:  # fmt: skip
    """Write ``folder/report.html``; returns its path.

    Parameters
    ----------
    folder
        The run folder (figure and replay links are relative to it).
    title
        Page title.
    markdown
        The run's summary, rendered as the page's body.
    flight_dirs
        Flight folders inside ``folder`` to list with their replays and figures.
    files
        Text files of the folder shown in full at the end (when present).
    """
    body = [markdown_to_html(markdown)]
    if flight_dirs:
        body.append(flight_section(folder, flight_dirs))
    for name in files:
        path = folder / name
        if path.is_file():
            body.append(f"<h2><code>{name}</code></h2><details><summary>show</summary>"
                        f"<pre>{html.escape(path.read_text(encoding='utf-8'))}</pre></details>")  # fmt: skip
    page = (f"<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{_STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")  # fmt: skip
    out = folder / "report.html"
    out.write_text(page, encoding="utf-8")
    return out
