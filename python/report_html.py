"""report.html beside report.md (python/report.py calls write_report_html).

The page is report.md's own text rendered to HTML (Python-Markdown with its
tables extension): the same tables, claim check and figures, from the same
numbers, with no statistics of its own. Before the results it adds a
"3-D replays" section linking each robot's replay page (hmpc view, written
beside it by `hmpc compare`: view_<robot>.html, or view.html for a run
directory) and saying which robots have none yet, with the command that
makes it. Links are relative, so the directory can be moved or served
as it is. Without the markdown package the page holds report.md as
preformatted text.
"""

from __future__ import annotations

import html
import os
import sys
from pathlib import Path

CSS = """
body { font: 14px/1.45 system-ui, sans-serif; color: #1d232b; max-width: 1200px;
  margin: 0 auto; padding: 0 16px 40px; }
h1 { font-size: 22px; } h2 { font-size: 18px; margin-top: 28px; border-bottom: 1px solid #d5dbe1; }
h3 { font-size: 15px; }
table { border-collapse: collapse; margin: 8px 0; font-size: 12.5px;
  font-variant-numeric: tabular-nums; }
th, td { border: 1px solid #cfd6de; padding: 2px 6px; }
th { background: #eef1f4; } tr:nth-child(even) td { background: #f8f9fa; }
img { max-width: 100%; border: 1px solid #e1e5ea; }
code { background: #f1f3f5; padding: 0 3px; border-radius: 3px; }
.replays a { font-weight: 600; }
"""


def _view_name(robot: str | None) -> str:
    """The replay page's file name, as hmpc/viewer.py names it."""
    here = str(Path(__file__).resolve().parent)
    if here not in sys.path:
        sys.path.insert(0, here)
    import view  # python/view.py: loads hmpc/viewer.py without the compiled module

    return view._viewer().view_file_name(robot)


def replays_html(root: Path, robots: list, single: bool) -> str:
    rows = []
    try:
        names = [_view_name(None if single else robot) for robot in robots]
    except (ImportError, OSError):  # no viewer beside this script: no replays to link
        names = [None] * len(robots)
    for robot, name in zip(robots, names):
        if name is not None and (root / name).is_file():
            cell = f'<a href="{html.escape(name)}">{html.escape(name)}</a>'
        else:
            cmd = f"hmpc view {root}" + ("" if single else f" --robot {robot}")
            cell = f"none yet: <code>{html.escape(cmd)}</code> writes it"
        rows.append(f"<tr><td>{html.escape(robot)}</td><td>{cell}</td></tr>")
    return ("<h2 id=\"replays\">3-D replays</h2>\n<p>Each page replays the robot's runs side by "
            "side in one time base (every controller of the table), in the browser, offline "
            "(docs/viewer.md).</p>\n<table class=\"replays\"><tr><th>robot</th><th>replay"
            "</th></tr>\n" + "\n".join(rows) + "\n</table>\n")


def markdown_html(md: str) -> str:
    try:
        import markdown
    except ImportError:
        return "<pre>" + html.escape(md) + "</pre>\n"
    return markdown.markdown(md, extensions=["tables"], output_format="html")


def render(md: str, title: str, replays: str) -> str:
    body = markdown_html(md)
    # The replays go before the results: after the title and the setting.
    at = body.find("<h2")
    body = body[:at] + replays + body[at:] if at >= 0 else body + replays
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
            f"{body}</body>\n</html>\n")


def write_report_html(root: Path, md: str, title: str, robots: list, single: bool) -> Path:
    """Writes ROOT/report.html from report.md's text `md` (atomically)."""
    out = Path(root) / "report.html"
    text = render(md, title, replays_html(Path(root), robots, single))
    tmp = out.with_name(f".{out.name}.tmp.{os.getpid()}")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    return out
