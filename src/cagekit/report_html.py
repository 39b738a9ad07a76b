"""The self-contained HTML form of ``cagekit report``: ``report.html`` beside ``report.md``.

:func:`write_report_html` turns the report's Markdown (the small subset ``cagekit report`` writes:
``#`` headings, paragraphs with ``inline code``, ``![alt](file.png)`` images on their own line and
pipe tables) into one HTML file that needs nothing else: every figure is embedded as a base64 PNG
(``data:`` URI), the style sheet is inline, there is no script and no external resource (not even a
favicon request), so the page can be mailed, archived or opened from any folder.  A last section
lists the run's configuration: the report's inputs, the cagekit version and each study's stored
configuration (the sweep configuration, refinement stage, spatial preset), as tables.

The page is checked in a real headless browser by ``tests/cli/test_report_html.py``: it loads with no
console error and every image decodes to a non-zero natural size.
"""

from __future__ import annotations

import base64
import html
import json
import re
from pathlib import Path

__all__ = ["markdown_to_html", "config_tables", "write_report_html"]

_IMAGE = re.compile(r"^!\[(?P<alt>[^\]]*)\]\((?P<src>[^)\s]+)\)$")
_CODE = re.compile(r"`([^`]+)`")
_MIME = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".svg": "image/svg+xml",
         ".gif": "image/gif", ".webp": "image/webp"}

_CSS = """
body { font-family: -apple-system, "Segoe UI", "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 0;
       color: #1d232a; background: #fff; line-height: 1.45; }
main { max-width: 1180px; margin: 0 auto; padding: 1.2em 2em 3em; }
h1 { font-size: 1.8em; margin: 0.4em 0 0.2em; }
h2 { font-size: 1.35em; margin-top: 1.8em; padding-bottom: 0.2em; border-bottom: 1px solid #d0d7de; }
h3 { font-size: 1.1em; margin-top: 1.4em; }
p.meta { color: #57606a; margin-top: 0; }
nav ul { margin: 0.3em 0 1em; padding-left: 1.3em; }
code { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 0.9em; background: #f3f5f7;
       padding: 0.05em 0.3em; border-radius: 3px; }
figure { margin: 1em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #e4e8ec; }
figcaption { color: #57606a; font-size: 0.9em; }
table { border-collapse: collapse; margin: 0.8em 0 1.2em; font-size: 0.92em; }
th, td { border: 1px solid #d0d7de; padding: 0.3em 0.7em; text-align: left; vertical-align: top; }
th { background: #f3f5f7; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
table.config td:first-child { white-space: nowrap; font-weight: 600; }
"""


def _inline(text: str) -> str:
    """Escape ``text`` and turn `code` spans into <code>."""
    parts = _CODE.split(text)
    return "".join(f"<code>{html.escape(p)}</code>" if k % 2 else html.escape(p) for k, p in enumerate(parts))


def _slug(text: str, used: set) -> str:
    base = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"
    slug, k = base, 2
    while slug in used:
        slug, k = f"{base}-{k}", k + 1
    used.add(slug)
    return slug


def _data_uri(path: Path) -> str:
    mime = _MIME.get(path.suffix.lower(), "application/octet-stream")
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _table(rows: list[str], css: str = "") -> str:
    head = _cells(rows[0])
    body = [c for c in (_cells(r) for r in rows[1:]) if not all(re.fullmatch(r":?-+:?", x) for x in c)]
    out = [f"<table{f' class={css!r}' if css else ''}>", "<thead><tr>" +
           "".join(f"<th>{_inline(c)}</th>" for c in head) + "</tr></thead>", "<tbody>"]
    for r in body:
        out.append("<tr>" + "".join(f"<td class=\"num\">{_inline(c)}</td>" if _is_number(c) else
                                    f"<td>{_inline(c)}</td>" for c in r) + "</tr>")
    out += ["</tbody>", "</table>"]
    return "\n".join(out)


def markdown_to_html(lines, folder) -> tuple[str, list[tuple[str, str]]]:
    """(HTML body, [(section id, heading)] of the ``##`` sections) of the report's Markdown ``lines``;
    images are read from ``folder`` and embedded.  Raises FileNotFoundError for a missing image."""
    folder = Path(folder)
    out: list[str] = []
    toc: list[tuple[str, str]] = []
    used: set = set()
    para: list[str] = []
    table: list[str] = []

    def flush():
        if para:
            out.append("<p>" + _inline(" ".join(para)) + "</p>")
            para.clear()
        if table:
            out.append(_table(table))
            table.clear()

    for raw in lines:
        line = raw.rstrip()
        if line.startswith("|"):
            if para:
                flush()
            table.append(line)
            continue
        if table:
            flush()
        if not line.strip():
            flush()
            continue
        m = re.match(r"^(#{1,4})\s+(.*)$", line)
        if m:
            flush()
            level, text = len(m.group(1)), m.group(2).strip()
            sid = _slug(text, used)
            if level == 2:
                toc.append((sid, text))
            out.append(f"<h{level} id=\"{sid}\">{_inline(text)}</h{level}>")
            continue
        m = _IMAGE.match(line.strip())
        if m:
            flush()
            alt, src = m.group("alt"), m.group("src")
            out.append(f"<figure><img src=\"{_data_uri(folder / src)}\" alt=\"{html.escape(alt)}\">"
                       f"<figcaption>{html.escape(alt)} (<code>{html.escape(src)}</code>)</figcaption></figure>")
            continue
        para.append(line.strip())
    flush()
    return "\n".join(out), toc


def _value(v) -> str:
    if isinstance(v, str):
        return html.escape(v)
    if isinstance(v, float):
        return html.escape(f"{v:.6g}")
    return "<code>" + html.escape(json.dumps(v, sort_keys=True, default=str)) + "</code>"


def config_tables(configuration: dict) -> str:
    """HTML tables of ``configuration``: {group: {key: value}} (a value that is not a dict is its own row of a
    first table).  Nested values are written as JSON."""
    plain = {k: v for k, v in configuration.items() if not isinstance(v, dict)}
    groups = {k: v for k, v in configuration.items() if isinstance(v, dict)}
    out = []
    for title, rows in ([("run", plain)] if plain else []) + list(groups.items()):
        out.append(f"<h3>{html.escape(str(title))}</h3>")
        out.append("<table class=\"config\"><tbody>")
        for k in sorted(rows):
            out.append(f"<tr><td>{html.escape(str(k))}</td><td>{_value(rows[k])}</td></tr>")
        out.append("</tbody></table>")
    return "\n".join(out)


def write_report_html(path, lines, folder, *, configuration: dict | None = None,
                      title: str = "cagekit report") -> Path:
    """Write the self-contained HTML page of the report's Markdown ``lines`` to ``path`` (figures read from
    ``folder`` and embedded; ``configuration`` (see :func:`config_tables`) as a last section).  Returns
    the path."""
    from cagekit import __version__

    body, toc = markdown_to_html(lines, folder)
    # The page's own title is the Markdown's first heading (written as <h1> by markdown_to_html).
    if configuration:
        toc.append(("configuration", "Configuration"))
        body += "\n<h2 id=\"configuration\">Configuration</h2>\n" + config_tables(configuration)
    nav = ""
    if toc:
        nav = "<nav><ul>" + "".join(f"<li><a href=\"#{sid}\">{_inline(t)}</a></li>" for sid, t in toc) + \
              "</ul></nav>"
    # The first heading stays first; the contents list follows it.
    head_end = body.find("</h1>")
    if head_end >= 0:
        cut = head_end + len("</h1>")
        body = body[:cut] + f"\n<p class=\"meta\">written by cagekit {html.escape(__version__)}</p>\n" + nav + \
            body[cut:]
    else:
        body = nav + body
    page = ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<title>{html.escape(title)}</title>\n"
            "<link rel=\"icon\" href=\"data:,\">\n"  # no favicon request (a console error on some servers)
            f"<style>{_CSS}</style>\n</head>\n<body>\n<main>\n{body}\n</main>\n</body>\n</html>\n")
    path = Path(path)
    path.write_text(page, encoding="utf-8")
    return path
