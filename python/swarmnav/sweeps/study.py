"""The paper-claims study: the method, the classic potential field and the method minus each part,
over many seeds, as success rates with 95 % Wilson intervals, a table and a bar chart.

The study is a sweep spec (``studies/paper-claims.yaml``) whose ``variants`` are the controller
configurations; ``run_study`` runs it, then writes ``DOCS/study/NAME.png`` (the chart),
``DOCS/study/NAME.md`` (the tables) and replaces the block between
``<!-- study:NAME:begin -->`` and ``<!-- study:NAME:end -->`` in ``DOCS/experiments.md``.

The whole study is thousands of runs (minutes), so this example does not run in the tests:

>>> from swarmnav.sweeps import run_study
>>> s = run_study("studies/paper-claims.yaml", "runs/study", seeds=5)   # doctest: +SKIP
>>> print(s.markdown)                                                    # doctest: +SKIP
"""
from __future__ import annotations

import dataclasses
import io
import os
import re
import typing
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

if typing.TYPE_CHECKING:
    from matplotlib.colors import ListedColormap

from .. import atomic
from .spec import SweepSpec, load_spec
from .runner import Outcome, run_sweep

#: What each variant of the paper-claims study is, for the tables' legend.
VARIANT_NOTES = {
    "full": "the paper's controller, every part on",
    "potential_field": "classic potential field: target + repulsion, no ⊥, gyroscopic, clustering or priority",
    "no_clustering": "full minus the clustering agent (every ray hit is its own obstacle)",
    "no_perpendicular": "full minus F_⊥ (the force around obstacles)",
    "no_gyroscopic": "full minus F_g (the gyroscopic force)",
    "no_priority": "full minus the priority system (always the free-path weights)",
}


@dataclasses.dataclass
class Study:
    """What ``run_study`` produced."""

    spec: SweepSpec
    outcome: Outcome
    markdown: str
    written: list


def _cell(s: dict) -> str:
    if s["success_rate"] is None:
        return "-"
    return f"{100 * s['success_rate']:.0f} % ({100 * s['ci_low']:.0f}–{100 * s['ci_high']:.0f})"


def study_tables(summary: Sequence[dict], spec: SweepSpec) -> str:
    """Two Markdown tables, scenarios down and variants across: success rate with its 95 % Wilson
    interval, then mean time to goal of the successful runs and collisions per run."""
    variants = list(spec.variants)
    scenarios = [s.name for s in spec.scenarios]
    cell = {(s["scenario"], s["variant"]): s for s in summary}

    def table(title: str, fmt: Callable[[dict], str]) -> list:
        lines = [f"| {title} | " + " | ".join(variants) + " |", "|---|" + "---|" * len(variants)]
        for name in scenarios:
            lines.append(f"| {name} | " + " | ".join(fmt(cell[(name, v)]) if (name, v) in cell else "-"
                                                     for v in variants) + " |")
        return lines

    def ttg(s: dict) -> str:
        t = s["mean_time_to_goal"]
        per_run = s["collisions"] / s["ok"] if s["ok"] else None
        return ("-" if t is None else f"{t:.1f} s") + (" / -" if per_run is None else f" / {per_run:.2g}")

    bad = sum(s["invalid"] + s["diverged"] + s["error"] for s in summary)
    seeds = len(spec.seeds)
    lines = [f"Success rate (all robots arrived, no collision) over {seeds} seeds per cell, "
             "with the 95 % Wilson interval:", ""]
    lines += table("scenario", _cell)
    lines += ["", "Mean time until the last robot arrived (successful runs only) / collisions per run "
                  "(robot–robot + robot–obstacle onsets):", ""]
    lines += table("scenario", ttg)
    notes = [f"`{v}`: {VARIANT_NOTES[v]}" for v in variants if v in VARIANT_NOTES]
    if notes:
        lines += ["", "Variants: " + "; ".join(notes) + "."]
    if bad:
        lines += ["", f"{bad} runs did not finish normally (invalid, diverged or error): see results.csv."]
    return "\n".join(lines) + "\n"


def study_chart(summary: Sequence[dict], spec: SweepSpec, path: str | os.PathLike) -> None:
    """Grouped bars, one group per scenario, one bar per variant: success rate with Wilson error bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    variants = list(spec.variants)
    scenarios = [s.name for s in spec.scenarios]
    cell = {(s["scenario"], s["variant"]): s for s in summary}
    width = 0.8 / len(variants)
    x = np.arange(len(scenarios))
    fig, ax = plt.subplots(figsize=(max(6.0, 0.3 * len(scenarios) * len(variants) + 1.5), 4.8), dpi=120)
    # tab10 is a ListedColormap; its stubs type .colors as any array-like, it is a list here.
    colors: Sequence[Any] = typing.cast("ListedColormap", plt.get_cmap("tab10")).colors  # type: ignore[assignment]
    for i, variant in enumerate(variants):
        rates, low, high = [], [], []
        for name in scenarios:
            s = cell.get((name, variant))
            if s is None or s["success_rate"] is None:
                rates.append(np.nan)
                low.append(0.0)
                high.append(0.0)
                continue
            rates.append(s["success_rate"])
            low.append(max(0.0, s["success_rate"] - s["ci_low"]))
            high.append(max(0.0, s["ci_high"] - s["success_rate"]))
        at = x - 0.4 + width * (i + 0.5)
        ax.bar(at, rates, width, yerr=[low, high], capsize=2, label=variant,
               color=colors[i % len(colors)], error_kw={"elinewidth": 0.8})
        for xi, rate in zip(at, rates):  # the number too: a 0 % bar is otherwise invisible
            if not np.isnan(rate):
                ax.text(xi, 0.01, f"{100 * rate:.0f}", ha="center", va="bottom", fontsize=6,
                        color="white" if rate > 0.08 else "black")
    ax.set_xticks(x, scenarios, rotation=20, ha="right")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate (95 % Wilson interval)")
    ax.set_title(f"{spec.name}: {len(spec.seeds)} seeds per bar")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, ncol=min(6, len(variants)), loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic.write_bytes(path, buf.getvalue())


def replace_block(text: str, name: str, body: str) -> Optional[str]:
    """``text`` with the block between the study's markers replaced, or None without the markers."""
    begin, end = f"<!-- study:{name}:begin -->", f"<!-- study:{name}:end -->"
    pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.S)
    if not pattern.search(text):
        return None
    return pattern.sub(lambda _: f"{begin}\n{body}{end}", text, count=1)


def run_study(spec_path: str | os.PathLike = "studies/paper-claims.yaml", out: str | os.PathLike = "runs/study", *,
              seeds: Optional[int] = None, workers: Optional[int] = None, client: Any = None,
              docs: Optional[str | os.PathLike] = "docs", resume: bool = False, progress: Optional[bool] = False,
              say: Optional[Callable[[str], None]] = None, where: str = "") -> Study:
    """Runs the study's sweep into ``out`` and writes its chart and tables under ``docs``.

    ``seeds``: seeds 0..N-1 instead of the spec's (a quick look). ``docs=None`` writes no docs.
    """
    spec = load_spec(spec_path)
    if seeds is not None:
        spec = spec.model_copy(update={"seeds": tuple(range(seeds))})
    say = say or (lambda _: None)
    runs = len(spec.scenarios) * len(spec.variants) * len(spec.seeds)
    say(f"study {spec.name}: {len(spec.scenarios)} scenarios x {len(spec.variants)} variants x "
        f"{len(spec.seeds)} seeds = {runs} runs {where}".rstrip())
    outcome = run_sweep(spec, out, workers=workers, client=client, resume=resume, progress=progress, say=say)
    markdown = study_tables(outcome.summary, spec)
    written = [Path(out) / "results.parquet"]
    if docs is not None:
        docs = Path(docs)
        picture = docs / "study" / f"{spec.name}.png"
        study_chart(outcome.summary, spec, picture)
        table = docs / "study" / f"{spec.name}.md"
        atomic.write_bytes(table, markdown.encode())
        written += [picture, table]
        page = docs / "experiments.md"
        if page.is_file():
            updated = replace_block(page.read_text(encoding="utf-8"), spec.name, markdown)
            if updated is not None:
                atomic.write_bytes(page, updated.encode())
                written.append(page)
    return Study(spec=spec, outcome=outcome, markdown=markdown, written=written)
