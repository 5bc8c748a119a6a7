"""The tuning report: which parameters moved, the training cost, the held-out set before and after."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Optional

from ..sweeps import SweepSpec, wilson_interval

if TYPE_CHECKING:
    from .spec import TuneSpec


def _plan_size(spec: SweepSpec) -> list:
    return [(e.name, s) for e in spec.scenarios for s in spec.seeds]


def aggregate(rows: list) -> dict:
    """Success over the runs with its 95 % Wilson interval, mean last-arrival time of the
    successful runs, mean fraction of robots arrived, collisions."""
    ran = [r for r in rows if r["status"] in ("ok", "diverged")]
    wins = [r for r in ran if r["status"] == "ok" and r.get("success")]
    low, high = wilson_interval(len(wins), len(ran))
    times = [r["time_to_goal_max"] for r in wins]
    arrived = [(r.get("arrived") or 0) / (r.get("robots") or 1) for r in ran]
    return {"runs": len(ran), "successes": len(wins), "rate": len(wins) / len(ran) if ran else None,
            "ci_low": low, "ci_high": high, "mean_time_to_goal": sum(times) / len(times) if times else None,
            "arrived": sum(arrived) / len(arrived) if arrived else None,
            "collisions": sum((r.get("collisions_robot_robot") or 0) + (r.get("collisions_robot_obstacle") or 0)
                              for r in ran if r["status"] == "ok"),
            "not_ok": len(rows) - len(ran)}


def scenario_group(name: str) -> str:
    """Trap layouts report by family (``trap-u-7`` -> ``trap-u``), files by name."""
    if name.startswith("trap-"):
        return name.rsplit("-", 1)[0]
    return name


# --- the report -------------------------------------------------------------------------------


def _rate(a: dict) -> str:
    if a["rate"] is None:
        return "-"
    return f"{a['successes']}/{a['runs']} = {100 * a['rate']:.0f} % ({100 * a['ci_low']:.0f}–{100 * a['ci_high']:.0f})"


def _secs(v: Optional[float]) -> str:
    return "-" if v is None else f"{v:.1f} s"


def _value(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def report_markdown(spec: TuneSpec, study, best: dict, before_cost, best_cost, held: dict) -> str:
    """The tuning report: what moved, the training cost, and the held-out set before and after."""
    import optuna

    states = [t.state for t in study.trials]
    done = sum(s == optuna.trial.TrialState.COMPLETE for s in states)
    failed = sum(s == optuna.trial.TrialState.FAIL for s in states)
    lines = [f"Study `{spec.name}`: {done} trials finished ({failed} failed or interrupted), "
             f"{len(_plan_size(spec.train))} training runs per trial "
             f"({len(spec.train.scenarios)} scenarios x {len(spec.train.seeds)} seeds).", "",
             f"Training cost (failed runs + mean of last arrival / duration, 1 for a failed run): "
             f"defaults {_cost(before_cost)}, best {_cost(best_cost)}.", "",
             "| parameter | range | default | tuned |", "|---|---|---|---|"]
    for p in spec.parameters:
        lines.append(f"| {p.name} | {p.describe()} | {_value(spec.defaults[p.name])} | {_value(best[p.name])} |")
    b, a = aggregate(held["before"]), aggregate(held["after"])
    both = _paired_times(held["before"], held["after"])
    lines += ["", f"Held-out set ({len(spec.held_out.scenarios)} scenarios x {len(spec.held_out.seeds)} seeds, "
                  "never run during tuning): success with its 95 % Wilson interval, mean time until the last "
                  "robot arrived (successful runs), robots arrived, collision onsets:", "",
              "| | success | mean last arrival | same runs, both succeeded | robots arrived | collisions |",
              "|---|---|---|---|---|---|",
              f"| defaults | {_rate(b)} | {_secs(b['mean_time_to_goal'])} | {_secs(both[0])} | "
              f"{_pct(b['arrived'])} | {b['collisions']} |",
              f"| tuned | {_rate(a)} | {_secs(a['mean_time_to_goal'])} | {_secs(both[1])} | "
              f"{_pct(a['arrived'])} | {a['collisions']} |", ""]
    lines += ["By scenario (trap layouts by family):", "",
              "| scenarios | runs | success, defaults | success, tuned | last arrival, defaults | last arrival, tuned |",
              "|---|---|---|---|---|---|"]
    groups = sorted({scenario_group(r["scenario"]) for r in held["before"]})
    for g in groups:
        gb = aggregate([r for r in held["before"] if scenario_group(r["scenario"]) == g])
        ga = aggregate([r for r in held["after"] if scenario_group(r["scenario"]) == g])
        lines.append(f"| {g} | {gb['runs']} | {_rate(gb)} | {_rate(ga)} | {_secs(gb['mean_time_to_goal'])} | "
                     f"{_secs(ga['mean_time_to_goal'])} |")
    bad = b["not_ok"] + a["not_ok"]
    if bad:
        lines += ["", f"{bad} held-out runs did not finish normally (invalid or error): see held_out/results.csv."]
    return "\n".join(lines) + "\n"


def _cost(v: Optional[float]) -> str:
    if v is None:
        return "-"
    return f"{v:.4f} ({int(v)} failed run{'' if int(v) == 1 else 's'})"


def _pct(v: Optional[float]) -> str:
    return "-" if v is None else f"{100 * v:.1f} %"


def _paired_times(before: list, after: list) -> tuple:
    """Mean last-arrival time of both variants over the runs both succeeded in (a like-for-like time)."""
    def ok(rows):
        return {(r["scenario"], r["seed"]): r["time_to_goal_max"] for r in rows
                if r["status"] == "ok" and r.get("success")}
    tb, ta = ok(before), ok(after)
    common = sorted(set(tb) & set(ta))
    if not common:
        return (None, None)
    return (sum(tb[k] for k in common) / len(common), sum(ta[k] for k in common) / len(common))
