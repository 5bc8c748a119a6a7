"""Sweep specs checked before the first run: seeds that do not fit 64 bits, plans too large to
hold, and grid, override and variant keys that are not keys of the scenario schema (with the
schema's "did you mean")."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from swarmnav.sweeps.errors import SweepError
from swarmnav.sweeps.spec import MAX_PLAN_RUNS, parse_spec

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture
def base(tmp_path):
    (tmp_path / "open-field.yaml").write_text((REPO / "scenarios" / "open-field.yaml").read_text())
    return tmp_path


def _spec(base, **doc):
    return parse_spec({"scenarios": ["open-field.yaml"], "seeds": 1, **doc}, source="s.yaml", base=base)


@pytest.mark.parametrize("seeds", [[2**63], [0, 2**64 + 5], [2**63 + 1, 3]])
def test_seeds_beyond_63_bits_are_refused_at_the_spec_check(base, seeds):
    with pytest.raises(SweepError) as info:
        _spec(base, seeds=seeds)
    assert info.value.path[0] == "seeds" and "2**63" in info.value.reason


def test_the_largest_seed_passes(base):
    assert _spec(base, seeds=[2**63 - 1]).seeds == (2**63 - 1,)


@pytest.mark.parametrize("seeds", [10**9, 10**7, MAX_PLAN_RUNS + 1])
def test_seed_counts_beyond_the_plan_limit_are_refused_at_once(base, seeds):
    with pytest.raises(SweepError) as info:
        _spec(base, seeds=seeds)  # would take gigabytes to plan
    assert info.value.path == ("seeds",) and f"{MAX_PLAN_RUNS:,}" in info.value.reason


def test_a_grid_whose_product_is_too_large_is_refused_with_the_count(base):
    grid = {"robot.radius": [0.1 + 0.001 * i for i in range(100)],
            "robot.max_speed": [1 + 0.01 * i for i in range(100)], "world.dt": [0.01, 0.02, 0.03]}
    with pytest.raises(SweepError) as info:
        _spec(base, seeds=10, grid=grid)
    assert "300,000 runs" in str(info.value) or "the plan has 300,000" in str(info.value)


@pytest.mark.parametrize("section,key,hint", [
    ("grid", "controller.d_formaton", "d_formation"),
    ("grid", "world.sede", "seed"),
    ("grid", "groups.0.start.grid.colums", "columns"),
    ("overrides", "robot.raduis", "radius"),
    ("overrides", "groups.*.goal_radiuss", "goal_radius"),
    ("variants", "controller.gamma_gyroo", None),
])
def test_misspelt_keys_are_refused_before_the_first_run(base, section, key, hint):
    value = {"grid": {key: [1.0]}, "overrides": {key: 1.0}, "variants": {"v": {key: 1.0}}}[section]
    with pytest.raises(SweepError) as info:
        _spec(base, **{section: value})
    text = str(info.value)
    assert text.startswith("s.yaml: " + section) and key.split(".")[-1] in text and "unknown" in text
    if hint:
        assert f"did you mean '{hint}" in text


def test_a_bad_value_of_a_right_key_is_not_a_spec_error(base):
    spec = _spec(base, grid={"robot.radius": [-1.0, 0.25]})  # the run with -1 is recorded as invalid
    assert spec.grid == {"robot.radius": [-1.0, 0.25]}


def test_the_cli_exits_2_on_a_misspelt_grid_key_and_runs_nothing(base):
    (base / "s.yaml").write_text("scenarios: [open-field.yaml]\nseeds: 2\ngrid:\n  controller.d_formaton: [1.0, 2.0]\n")
    p = subprocess.run([sys.executable, "-m", "swarmnav", "sweep", str(base / "s.yaml"), "--out", str(base / "out")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    assert "did you mean 'd_formation'" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert not (base / "out").exists()
