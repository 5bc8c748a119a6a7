"""The paper-claims study: its table, chart and docs block, and the shipped study and benchmark specs."""
from __future__ import annotations

# Installed by the README's test command (pip install ".[test,sweep,dask]"): missing is a failure.
import pandas as pd

from swarmnav.scenario import parse_scenario
from swarmnav.sweeps import load_spec, plan
from support.sweep_specs import FAST, OPEN, REPO, cli, write_spec



# --- the study --------------------------------------------------------------------------------


def test_study_writes_table_chart_and_docs_block(tmp_path):
    study = {"name": "mini", "scenarios": [OPEN], "seeds": 5, "overrides": {**FAST, "groups.*.start.jitter": 0.3},
             "variants": {"full": {}, "potential_field": {"controller.kind": "potential_field"},
                          "no_priority": {"controller.use_priority": False}}}
    spec = write_spec(tmp_path / "mini.yaml", study)
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "experiments.md").write_text("# E\n\n<!-- study:mini:begin -->\nold\n<!-- study:mini:end -->\n\nkept\n")
    r = cli("study", "--spec", str(spec), "--seeds", "2", "--out", str(tmp_path / "out"), "--docs", str(docs),
            "--workers", "2")
    assert r.returncode == 0, r.stderr
    picture = docs / "study" / "mini.png"
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.stat().st_size > 10_000
    page = (docs / "experiments.md").read_text()
    assert "old" not in page and page.endswith("<!-- study:mini:end -->\n\nkept\n")
    assert "| scenario | full | potential_field | no_priority |" in page
    assert "over 2 seeds per cell" in page and "| open-field | 100 % (34–100) |" in page
    assert (docs / "study" / "mini.md").read_text() in page
    assert len(pd.read_parquet(tmp_path / "out" / "results.parquet")) == 6


def test_the_paper_claims_study_spec():
    spec = load_spec(REPO / "studies" / "paper-claims.yaml")
    assert list(spec.variants) == ["full", "potential_field", "no_clustering", "no_perpendicular",
                                   "no_gyroscopic", "no_priority"]
    assert spec.seeds == tuple(range(50))
    names = [s.name for s in spec.scenarios]
    assert {"paper-wall", "paper-corridor", "paper-c-shape"} <= set(names) and "open-field" not in names
    runs = plan(spec)
    assert len(runs) == len(names) * 6 * 50
    for r in runs[::50]:  # one seed of every scenario x variant: the overrides all validate
        s = parse_scenario(r.task["doc"], source=r.task["source"], overrides=r.task["overrides"])
        assert all(g.start.jitter == 0.3 for g in s.groups)


def test_the_benchmark_spec():
    spec = load_spec(REPO / "studies" / "benchmark-paper.yaml")
    assert [s.name for s in spec.scenarios] == ["paper-c-shape", "paper-corridor", "paper-wall"]
    assert len(plan(spec)) == 300
