"""The engine's controller registry seen from Python: the kinds the loader accepts, each kind's
term table as the world records it, and the run folder keeping that table."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav import _core
from swarmnav.pictures import insight
from swarmnav.scenario import controller_kinds

ROOT = Path(__file__).resolve().parents[3]
TINY = {"name": "tiny", "world": {"duration": 0.6, "dt": 0.03},
        "groups": [{"name": "a", "count": 2, "target": [20, 0], "start": {"positions": [[0, 0], [0, 3]]}}],
        "obstacles": [{"circle": {"center": [3, 0.5], "radius": 0.8}}]}  # fmt: skip


def test_the_loader_offers_the_registrys_kinds_and_python():
    assert controller_kinds() == tuple(_core.controller_kinds()) + ("python",)
    assert _core.controller_kinds()[0] == "paper"  # the default kind


@pytest.mark.parametrize("kind", _core.controller_kinds())
def test_each_kind_records_its_own_term_table(kind):
    s = swarmnav.parse_scenario({**TINY, "controller": {"kind": kind}})
    r = swarmnav.run(s, introspection=True, progress=False)
    names, signs = _core.controller_terms(kind), _core.controller_term_signs(kind)
    assert [str(n) for n in r.introspection["term_names"]] == names
    assert list(r.introspection["term_signs"]) == signs
    frames, n = r.positions.shape[:2]
    assert r.introspection["weights"].shape == (frames, n, len(names))
    assert r.introspection["terms"].shape == (frames, n, len(names), 2)
    assert list(_core.make_controller(kind).term_names()) == names


def test_the_paper_kinds_weighted_terms_add_up_to_the_force():
    # u = Σ sign·weight·term, with the signs from the table (the damping's −1): the recorded force
    # is the sum of the contributions, to float32 rounding.
    s = swarmnav.parse_scenario(TINY)
    r = swarmnav.run(s, introspection=True, progress=False)
    assert list(r.introspection["term_signs"]) == [1.0, 1.0, 1.0, -1.0]
    total = insight.contributions(r).sum(axis=2)[1:]
    force = np.asarray(r.introspection["force"], np.float64)[1:]
    assert np.allclose(total, force, rtol=1e-5, atol=1e-4)


def test_the_run_folder_keeps_the_term_table(tmp_path):
    s = swarmnav.parse_scenario({**TINY, "controller": {"kind": "social_force"}})
    r = swarmnav.run(s, introspection=True, progress=False)
    back = swarmnav.load_run(r.save(tmp_path / "run"))
    assert back.introspection is not None
    assert [str(x) for x in back.introspection["term_names"]] == _core.controller_terms("social_force")
    assert list(back.introspection["term_signs"]) == _core.controller_term_signs("social_force")


def test_a_run_folder_without_term_signs_takes_its_kinds(tmp_path):
    s = swarmnav.parse_scenario(TINY)
    r = swarmnav.run(s, introspection=True, progress=False)
    out = r.save(tmp_path / "run")
    with np.load(out / "introspection.npz") as z:
        old = {k: z[k] for k in z.files if k != "term_signs"}  # as written before the signs were saved
    np.savez(out / "introspection.npz", **old)
    back = swarmnav.load_run(out)
    assert list(back.introspection["term_signs"]) == _core.controller_term_signs("paper")


def test_world_memory_shows_the_kinds_own_fields():
    w = _core.World()
    w.add_robot((0.0, 0.0), (5.0, 0.0))
    w.set_controller(_core.make_controller("bug2"))
    w.step(2)
    assert set(w.memory(0)) == {"following", "hit_goal_distance", "time"}
    assert w.memory(0)["time"] == pytest.approx(2 * 0.03)
    with pytest.raises(RuntimeError, match="already started"):
        w.set_controller(_core.make_controller("paper"))
