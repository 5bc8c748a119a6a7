"""The robustness study: success against the level of each kind of sensor and actuation noise.

A study file (``studies/robustness.yaml``) names scenario files and random-trap families, the
controller kinds and kinematics to compare, and for each noise kind the scenario key it sets and
its levels (the first is "none"). Every run is (scenario, controller, kinematics, noise kind,
level, seed); level "none" is run once and shared by every kind. Trap families draw a new trap
per seed (``swarmnav.traps``). ``run_robustness`` writes ``rows.jsonl`` (resumable), then one
figure per noise kind (success rate with 95 % Wilson intervals against the level, one line per
controller and kinematics, all scenarios pooled, plus a panel per scenario) and the tables into
the block between ``<!-- robustness:begin -->`` and ``<!-- robustness:end -->`` of
``DOCS/robustness-study.md``.

>>> from swarmnav.sweeps.robustness import run_robustness                                  # doctest: +SKIP
>>> run_robustness("studies/robustness.yaml", "runs/robustness", seeds=3, workers=2)  # doctest: +SKIP
"""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import io
import json
import re
import time
from pathlib import Path
from typing import Any, Optional, Sequence


from .. import atomic
from ..engine import run
from ..scenario import ScenarioError, load_scenario, parse_scenario, traps
from ..scenario.strict_yaml import load_yaml_file
from .journal import read_journal
from .tables import wilson_interval

BEGIN, END = "<!-- robustness:begin -->", "<!-- robustness:end -->"


@dataclasses.dataclass(frozen=True)
class NoiseKind:
    name: str
    key: str          # scenario key path, e.g. sensing.ray_noise
    levels: tuple     # first: none
    unit: str = ""


@dataclasses.dataclass(frozen=True)
class StudySpec:
    name: str
    seeds: int
    scenarios: tuple      # scenario file paths
    trap_families: tuple  # swarmnav.traps families
    overrides: dict
    controllers: tuple
    kinematics: tuple
    noise: tuple          # NoiseKind, in file order
    description: str = ""


def load_study(path) -> StudySpec:
    """Reads a robustness study file; a bad key raises ScenarioError naming it."""
    path = Path(path)
    src = str(path)
    doc = load_yaml_file(src, ScenarioError, "robustness study")
    if not isinstance(doc, dict) or "noise" not in doc:
        raise ScenarioError(src, (), "a robustness study needs a noise: section")
    allowed = {"name", "description", "seeds", "scenarios", "trap_families", "overrides", "controllers",
               "kinematics", "noise"}
    for key in doc:
        if key not in allowed:
            raise ScenarioError(src, (key,), f"unknown key; expected one of {', '.join(sorted(allowed))}")
    noise = []
    for name, entry in (doc["noise"] or {}).items():
        if not isinstance(entry, dict) or set(entry) - {"key", "levels", "unit"} or "key" not in entry:
            raise ScenarioError(src, ("noise", name), "expected {key: <scenario key>, levels: [...], unit: ...}")
        levels = entry.get("levels")
        if not isinstance(levels, list) or len(levels) < 2:
            raise ScenarioError(src, ("noise", name, "levels"), "expected a list of at least 2 levels (the first: none)")
        noise.append(NoiseKind(name, str(entry["key"]), tuple(levels), str(entry.get("unit", ""))))
    families = tuple(doc.get("trap_families") or ())
    for i, fam in enumerate(families):
        if fam not in traps.FAMILIES:
            raise ScenarioError(src, ("trap_families", i), f"must be one of {', '.join(traps.FAMILIES)} (got {fam!r})")
    seeds = doc.get("seeds", 20)
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ScenarioError(src, ("seeds",), f"expected a positive integer (got {seeds!r})")
    return StudySpec(
        name=str(doc.get("name", path.stem)), seeds=seeds,
        scenarios=tuple(str((path.parent / p).resolve()) for p in doc.get("scenarios") or ()),
        trap_families=families, overrides=dict(doc.get("overrides") or {}),
        controllers=tuple(doc.get("controllers") or ("paper",)),
        kinematics=tuple(doc.get("kinematics") or ("holonomic",)), noise=tuple(noise),
        description=str(doc.get("description", "")))


def scenario_names(spec: StudySpec) -> list:
    return [Path(p).stem for p in spec.scenarios] + [f"trap-{f}" for f in spec.trap_families]


def plan(spec: StudySpec, seeds: Optional[int] = None) -> list[dict]:
    """Every run of the study as a task dict; the none level once per (scenario, controller, kinematics, seed).
    Seed by seed, so that a study stopped early has every cell for its first seeds."""
    n = seeds or spec.seeds
    tasks = []
    for seed in range(n):
        for scen in scenario_names(spec):
            for ctrl in spec.controllers:
                for kin in spec.kinematics:
                    base = dict(scenario=scen, controller=ctrl, kinematics=kin, seed=seed)
                    tasks.append(base | {"kind": "none", "level": None})
                    for kind in spec.noise:
                        for level in kind.levels[1:]:
                            tasks.append(base | {"kind": kind.name, "level": level})
    return tasks


def task_key(t: dict) -> str:
    return f"{t['scenario']}|{t['controller']}|{t['kinematics']}|{t['kind']}|{t['level']}|{t['seed']}"


def _overrides(spec: StudySpec, t: dict, groups: Optional[int] = None) -> list:
    """The run's overrides. ``groups``: set the robot keys in each of that many groups instead (a
    generated scenario comes fully resolved: its groups carry every robot and model key)."""
    out = [] if groups is not None else [f"{k}={v}" for k, v in spec.overrides.items()]
    out += [f"world.seed={t['seed']}", f"controller.kind={t['controller']}"]
    robot = {"robot.kinematics": t["kinematics"]}
    if t["kind"] != "none":
        robot[next(k.key for k in spec.noise if k.name == t["kind"])] = t["level"]
    for key, value in robot.items():
        if groups is None:
            out.append(f"{key}={value}")
        else:  # robot.kinematics -> groups.g.kinematics; sensing.x -> groups.g.sensing.x
            local = key.removeprefix("robot.")
            out += [f"groups.{g}.{local}={value}" for g in range(groups)]
    return out


def task_scenario(spec: StudySpec, t: dict):
    """The scenario one task runs (noise, kinematics, controller and seed applied)."""
    if t["scenario"].startswith("trap-") and t["scenario"][5:] in spec.trap_families:
        trap = traps.scenario(t["scenario"][5:], 1000 + t["seed"])
        return parse_scenario(trap.to_dict(), source=trap.name, overrides=_overrides(spec, t, groups=len(trap.groups)))
    path = next(p for p in spec.scenarios if Path(p).stem == t["scenario"])
    return load_scenario(path, _overrides(spec, t))


def run_task(spec: StudySpec, t: dict) -> dict:
    """One run; the row the tables are made of."""
    started = time.perf_counter()
    s = task_scenario(spec, t)
    m = run(s, threads=1, progress=False).metrics
    return t | {"key": task_key(t), "success": bool(m["success"]), "arrived": m["arrived"], "robots": m["robots"],
                "collisions": m["collisions"]["robot_robot"] + m["collisions"]["robot_obstacle"],
                "wall": round(time.perf_counter() - started, 3)}


def _run_one(args):
    spec, t = args
    try:
        return run_task(spec, t)
    except Exception as exc:  # a run that cannot run is a row too, not a lost study
        return t | {"key": task_key(t), "success": False, "error": f"{type(exc).__name__}: {exc}"}


def study_row_problem(row: dict) -> Optional[str]:
    """What is wrong with a parsed row of a study's journal (None: nothing): the fields the
    summary reads must have the types ``run_task`` writes."""
    text = ("key", "kind", "scenario", "controller", "kinematics")
    for name in text:
        if not isinstance(row.get(name), str):
            return f"{name}: must be text (got {json.dumps(row.get(name))[:40]})"
    if not isinstance(row.get("success"), bool):
        return f"success: must be true or false (got {json.dumps(row.get('success'))[:40]})"
    for name in ("seed", "collisions", "arrived", "robots"):
        v = row.get(name)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int)):
            return f"{name}: must be an integer (got {json.dumps(v)[:40]})"
    level = row.get("level")
    if level is not None and (isinstance(level, bool) or not isinstance(level, (int, float, str))):
        return f"level: must be a number, text or null (got {json.dumps(level)[:40]})"
    return None


def run_robustness(study_path, out, *, seeds: Optional[int] = None, workers: int = 2, docs="docs",
                   progress: bool = True, report_only: bool = False) -> dict:
    """Runs (or resumes) the study into ``out`` and writes its figures and tables under ``docs``.
    ``report_only``: run nothing, report the rows already in ``out`` (a study stopped early)."""
    spec = load_study(study_path)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    journal = out / "rows.jsonl"
    rows = read_journal(journal, repair=True, check=study_row_problem)
    tasks = [] if report_only else [t for t in plan(spec, seeds) if task_key(t) not in rows]
    started = time.perf_counter()
    with journal.open("a") as log, cf.ProcessPoolExecutor(max_workers=workers) as pool:
        for k, row in enumerate(pool.map(_run_one, [(spec, t) for t in tasks], chunksize=4)):
            rows[row["key"]] = row
            log.write(json.dumps(row) + "\n")
            log.flush()
            if progress and (k + 1) % 50 == 0:
                print(f"  {k + 1}/{len(tasks)} runs, {time.perf_counter() - started:.0f} s", flush=True)
    wanted = {task_key(t) for t in plan(spec, seeds)}
    table = [r for key, r in rows.items() if key in wanted]
    written = write_report(spec, table, Path(docs), seeds or spec.seeds, study_path,
                           complete=complete_seeds(spec, rows.keys(), seeds or spec.seeds))
    return {"runs": len(table), "written": written}


def summarise(spec: StudySpec, rows: Sequence[dict]) -> list[dict]:
    """Success with its Wilson interval per (kind, level, controller, kinematics, scenario or 'all')."""
    cells: dict = {}
    for r in rows:
        kinds = [k.name for k in spec.noise] if r["kind"] == "none" else [r["kind"]]
        for kind in kinds:
            level = next(k for k in spec.noise if k.name == kind).levels[0] if r["kind"] == "none" else r["level"]
            for scen in (r["scenario"], "all"):
                c = cells.setdefault((kind, level, r["controller"], r["kinematics"], scen), [0, 0, 0])
                c[0] += bool(r["success"])
                c[1] += 1
                c[2] += int(r.get("collisions", 0) or 0)
    out = []
    for (kind, level, ctrl, kin, scen), (wins, n, coll) in cells.items():
        lo, hi = wilson_interval(wins, n)
        out.append(dict(kind=kind, level=level, controller=ctrl, kinematics=kin, scenario=scen, successes=wins,
                        runs=n, rate=wins / n, low=lo, high=hi, collisions=coll))
    return out


def _figure(spec: StudySpec, kind: NoiseKind, summary: list, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenarios = ["all"] + scenario_names(spec)
    fig, axes = plt.subplots(1, len(scenarios), figsize=(3.1 * len(scenarios), 3.0), sharey=True, squeeze=False)
    x = list(range(len(kind.levels)))
    for ax, scen in zip(axes[0], scenarios):
        for ctrl in spec.controllers:
            for kin in spec.kinematics:
                pts = {s["level"]: s for s in summary if s["kind"] == kind.name and s["controller"] == ctrl
                       and s["kinematics"] == kin and s["scenario"] == scen}
                ys = [pts[lv]["rate"] if lv in pts else float("nan") for lv in kind.levels]
                lo = [pts[lv]["rate"] - pts[lv]["low"] if lv in pts else 0 for lv in kind.levels]
                hi = [pts[lv]["high"] - pts[lv]["rate"] if lv in pts else 0 for lv in kind.levels]
                ax.errorbar(x, ys, yerr=[lo, hi], marker="o" if kin == "holonomic" else "s", capsize=2,
                            linestyle="-" if kin == "holonomic" else "--", label=f"{ctrl}, {kin}")
        ax.set_title("all scenarios" if scen == "all" else scen, fontsize=9)
        ax.set_xticks(x, [f"{lv:g}" for lv in kind.levels], fontsize=8)
        ax.set_xlabel(f"{kind.key}" + (f" ({kind.unit})" if kind.unit else ""), fontsize=8)
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("success rate (95 % Wilson)")
    axes[0][0].legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    atomic.write_bytes(path, buf.getvalue())


def tables(spec: StudySpec, summary: list) -> str:
    """One Markdown table per noise kind, all scenarios pooled: levels down, (controller, kinematics) across."""
    combos = [(c, k) for c in spec.controllers for k in spec.kinematics]
    lines = []
    for kind in spec.noise:
        lines += [f"**{kind.name}** (`{kind.key}`{', ' + kind.unit if kind.unit else ''})", "",
                  "| level | " + " | ".join(f"{c}, {k}" for c, k in combos) + " |", "|---|" + "---|" * len(combos)]
        for lv in kind.levels:
            cells = []
            for c, k in combos:
                s = next((s for s in summary if s["kind"] == kind.name and s["level"] == lv and s["controller"] == c
                          and s["kinematics"] == k and s["scenario"] == "all"), None)
                cells.append("-" if s is None else
                             f"{100 * s['rate']:.0f} % ({100 * s['low']:.0f}–{100 * s['high']:.0f}), {s['runs']} runs")
            lines.append(f"| {lv:g} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def complete_seeds(spec: StudySpec, keys, seeds: int) -> int:
    """How many seeds, from 0 up, have every run done (a study stopped early has the first few)."""
    done = set(keys)
    n = 0
    while n < seeds and all(task_key(t) in done for t in plan(spec, n + 1) if t["seed"] == n):
        n += 1
    return n


def write_report(spec: StudySpec, rows: list, docs: Path, seeds: int, study_path,
                 complete: Optional[int] = None) -> list:
    summary = summarise(spec, rows)
    images = docs / "images" / "robustness"
    written = []
    done = seeds if complete is None else complete
    partial = f" (asked for {seeds}; every run of seeds 0–{done - 1}, and {len(rows) - done * len(plan(spec, 1))} " \
              f"runs of the next)" if done < seeds else ""
    body = [f"Seeds: {done}{partial}, from `swarmnav study --spec {study_path} --seeds {seeds}`; "
            f"{len(rows)} runs; errors: {sum(1 for r in rows if r.get('error'))}.", ""]
    for kind in spec.noise:
        path = images / f"{kind.name}.png"
        _figure(spec, kind, summary, path)
        written.append(path)
        body.append(f"![{kind.name}](images/robustness/{kind.name}.png)")
        body.append("")
    body.append(tables(spec, summary))
    doc = docs / "robustness-study.md"
    text = doc.read_text() if doc.is_file() else f"# Robustness study\n\n{BEGIN}\n{END}\n"
    if BEGIN not in text:
        text += f"\n{BEGIN}\n{END}\n"
    block = f"{BEGIN}\n" + "\n".join(body) + f"\n{END}"
    text = re.sub(re.escape(BEGIN) + ".*?" + re.escape(END), lambda _: block, text, flags=re.S)
    atomic.write_bytes(doc, text.encode())
    written.append(doc)
    return written
