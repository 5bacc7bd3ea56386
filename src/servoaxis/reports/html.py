"""HTML reports: the demo's one page, and a campaign's summary page.

Every number on a page is computed from the result it describes; figures are
embedded as PNG files beside the page.
"""

import html
import os
from pathlib import Path

from ..sim.metrics import format_metrics

# docs/results/full_report.html repeats this style (and the page's head) deliberately: it is a
# generated artefact, this template's output (`servoaxis report out/campaigns/full.csv --out
# docs/results/full_report.html`, docs/results/README.md), committed so the results can be read
# without a run; regenerate it rather than edit it.
_STYLE = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 1em 0; }
td, th { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
th { background: #eee; }
td.l, th.l { text-align: left; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
pre { background: #f6f6f6; padding: 0.6em; }
"""


def page(title, body):
    return (
        f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{_STYLE}</style></head><body><h1>{html.escape(title)}</h1>\n{body}\n</body></html>\n"
    )


def table(rows, header=None):
    out = ["<table>"]
    if header:
        out.append("<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr>")
    for row in rows:
        cells = []
        for j, cell in enumerate(row):
            cls = " class='l'" if j == 0 else ""
            cells.append(f"<td{cls}>{html.escape(str(cell))}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def figure(path, caption, base):
    rel = os.path.relpath(path, base)
    return f"<figure><img src='{html.escape(rel)}'><figcaption>{html.escape(caption)}</figcaption></figure>"


def write_demo_report(path, scenario, metrics, figures):
    """One page: the scenario, the key numbers, the paper's figures."""
    path = Path(path)
    rows = [line.split(None, 1) for line in format_metrics(metrics).splitlines()]
    body = [
        f"<p>Scenario <b>{html.escape(scenario.name)}</b>: {scenario.stop_time:g} s closed loop, "
        f"trajectory {html.escape(str(scenario.trajectory))}, plant {html.escape(str(scenario.plant))}.</p>",
        "<h2>Key numbers</h2>",
        table(rows, ["figure", "value"]),
        "<h2>Figures</h2>",
    ]
    body += [figure(p, caption, path.parent) for caption, p in figures.items()]
    path.write_text(page("servoaxis: the paper's experiment", "\n".join(body)))
    return path
