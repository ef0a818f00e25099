"""The replication report: one self-contained HTML page (figures inlined, no server, no network)."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

import pandas as pd


def _table(frame: pd.DataFrame) -> str:
    return frame.to_html(index=False, float_format=lambda x: f"{x:.3g}", na_rep="–", border=0, classes="t")


def _figure(path: Path, caption: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode()
    return (f'<figure><img alt="{html.escape(Path(path).name)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def build(out: Path, profile: str, figures: list[tuple[Path, str]], tables: dict[str, pd.DataFrame],
          experts: dict[str, dict], meta: dict) -> None:
    """Write the report to `out`. figures: (png, caption); tables: section title -> table (claims first)."""
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>QDP-HRL replication — {html.escape(profile)}</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
        "table.t{border-collapse:collapse;font-size:13px}table.t td,table.t th{border:1px solid #ccc;padding:3px 6px}"
        "figure{display:inline-block;margin:6px;width:48%}figure img{width:100%}"
        "figcaption{font-size:12px;color:#444}pre{background:#f6f6f6;padding:8px;overflow:auto;font-size:12px}"
        "</style></head><body>",
        f"<h1>QDP-HRL replication report — profile <code>{html.escape(profile)}</code></h1>",
        "<p>Luo et al., <i>Human-in-the-Loop Reinforcement Learning in Continuous-Action Space</i>, IEEE TNNLS 2024. "
        "Intervals are 95% (stratified) bootstrap intervals over seeds. Scores are expert-normalised: "
        "(return − random policy) / (expert − random policy), with both measured, not typed in.</p>",
    ]
    for title, frame in tables.items():
        parts += [f"<h2>{html.escape(title)}</h2>", _table(frame)]
    parts.append("<h2>Figures</h2>")
    parts += [_figure(p, c) for p, c in figures]
    parts.append("<h2>Expert records</h2>")
    for task, record in experts.items():
        brief = {k: {x: record[k].get(x) for x in ("eval_mean", "eval_std", "step", "seed", "target",
                                                   "target_reached", "sha256")} for k in ("expert", "subexpert")}
        parts.append(f"<h3>{html.escape(task)}</h3><pre>{html.escape(json.dumps(brief, indent=1))}</pre>")
    parts.append("<h2>Configuration, versions, revision</h2>")
    parts.append(f"<pre>{html.escape(json.dumps(meta, indent=1, sort_keys=True, default=str))}</pre>")
    parts.append("</body></html>")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    tmp.write_text("\n".join(parts))
    tmp.replace(out)
