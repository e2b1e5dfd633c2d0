"""``report.html`` of ``gearsim paper``: each figure beside the paper's statement and the number
measured here.

A single self-contained page (images referenced by relative path, next to it in the output
directory); no template engine, every value escaped.

Examples
--------
>>> import tempfile, pathlib
>>> from gearsim.paper.report import write_report
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> claim = {"id": "c", "figures": [], "paper": "A < B", "measured": {"a": 1.0}, "reproduced": True, "note": ""}
>>> write_report(d / "r.html", {"claims": [claim], "settings": {}, "reproduced": 1, "differs": []})
>>> "A &lt; B" in (d / "r.html").read_text()
True
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

from .._core import __version__

_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 70rem; margin: 2rem auto; padding: 0 1rem; color: #222; }
section { border-top: 1px solid #ccc; padding: 1rem 0; display: grid; grid-template-columns: 1fr 1fr; gap: 1.5rem; }
img { max-width: 100%; border: 1px solid #eee; }
.ok { color: #176317; font-weight: bold; } .differs { color: #a33; font-weight: bold; }
table { border-collapse: collapse; font-size: 0.9rem; } td { padding: 0.1rem 0.6rem; vertical-align: top; }
code { font-size: 0.85rem; }
"""


def _number(x: Any) -> str:
    if isinstance(x, bool) or x is None:
        return str(x)
    if isinstance(x, float):
        return f"{x:.6g}"
    if isinstance(x, list):
        return "[" + ", ".join(_number(v) for v in x) + "]"
    if isinstance(x, dict):
        return "{" + ", ".join(f"{k}: {_number(v)}" for k, v in x.items()) + "}"
    return str(x)


def _claim(c: dict[str, Any]) -> str:
    status = ('<span class="ok">reproduced</span>' if c["reproduced"]
              else '<span class="differs">differs from the paper</span>')
    rows = "".join(f"<tr><td><code>{html.escape(k)}</code></td><td>{html.escape(_number(v))}</td></tr>"
                   for k, v in c["measured"].items())
    images = "".join(f'<img src="{html.escape(f)}" alt="{html.escape(f)}">' for f in c["figures"])
    return (f'<section id="{html.escape(c["id"])}"><div>{images}</div><div>'
            f'<h2>{html.escape(c["id"].replace("_", " "))}</h2>'
            f'<p><b>Paper:</b> {html.escape(c["paper"])}</p><p><b>Here:</b> {status}</p>'
            f'<table>{rows}</table><p>{html.escape(c["note"])}</p></div></section>')


def write_report(path: Path, summary: dict[str, Any]) -> None:
    """Write the HTML report of a ``summary.json`` dictionary to ``path``."""
    claims = summary["claims"]
    settings = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(_number(v))}</td></tr>"
                       for k, v in summary["settings"].items())
    index = "".join(f'<li><a href="#{html.escape(c["id"])}">{html.escape(c["id"])}</a>'
                    f'{"" if c["reproduced"] else " (differs)"}</li>' for c in claims)
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>gearsim: the paper reproduced</title>"
            f"<style>{_STYLE}</style></head><body>"
            f"<h1>Nonlinear dynamic analysis and defect detection of gears, reproduced by gearsim {__version__}</h1>"
            f"<p>{summary['reproduced']} of {len(claims)} statements reproduced. Every number below is measured "
            f"by this run and stored in <code>summary.json</code>.</p>"
            f"<table>{settings}</table><ul>{index}</ul>{''.join(_claim(c) for c in claims)}</body></html>")
    Path(path).write_text(page, encoding="utf-8")
