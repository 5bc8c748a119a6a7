"""The optuna study: trials scored on the training set on the sweep machinery, then the held-out set
before and after (see swarmnav.tuning for the spec and the cost)."""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any, Callable, Optional

from ..sweeps import SweepSpec, run_sweep
from ..sweeps.plan import yaml_text
from .report import _plan_size, aggregate, report_markdown
from .spec import STORAGE, TuneError, TuneSpec, load_tune_spec, parse_tune_spec

# --- scoring ----------------------------------------------------------------------------------


def run_cost(row: dict) -> Optional[tuple]:
    """(failed, time) of one finished run: time = last arrival / duration for a success, 1 for a
    failure (a diverged run is a failure); None for invalid and error runs."""
    status = row.get("status")
    if status == "diverged":
        return (True, 1.0)
    if status != "ok":
        return None
    if row.get("success"):
        return (False, float(row["time_to_goal_max"]) / float(row["duration"]))
    return (True, 1.0)


def variant_name(values: dict) -> str:
    """A trial's variant name: a digest of its parameter values, so the same values reuse the same runs."""
    text = json.dumps(values, sort_keys=True, separators=(",", ":"))
    return "p-" + hashlib.sha256(text.encode()).hexdigest()[:12]


def _durations(spec: SweepSpec) -> dict:
    from ..scenario import parse_scenario

    out = {}
    for e in spec.scenarios:
        overrides = [f"{k}={yaml_text(v)}" for k, v in spec.overrides.items() if k.startswith("world.")]
        out[e.name] = parse_scenario(e.doc, source=e.source, overrides=overrides).world.duration
    return out


def evaluate(spec: SweepSpec, variants: dict, out: Path, *, workers=None, client=None,
             progress=False) -> dict:
    """Runs every variant ({name: {param: value}}) on a run set into ``out`` (resumable journal);
    returns {name: rows}, each row with its scenario's ``duration`` added."""
    sweep_spec = spec.model_copy(update={"variants": {name: {f"controller.{k}": v for k, v in values.items()}
                                                          for name, values in variants.items()}})
    outcome = run_sweep(sweep_spec, out, workers=workers, client=client, resume=True, progress=progress)
    durations = _durations(spec)
    rows: dict = {name: [] for name in variants}
    for row in outcome.table.to_dict("records"):
        row = {k: (None if _is_na(v) else v) for k, v in row.items()}
        row["duration"] = durations[row["scenario"]]
        rows[row["variant"]].append(row)
    return rows


def _is_na(v: Any) -> bool:
    try:
        import pandas as pd

        return v is pd.NA or (isinstance(v, float) and math.isnan(v))
    except ImportError:  # pragma: no cover
        return False


def trial_value(rows: list) -> tuple:
    """(cost, None) or (None, why the trial failed). cost = failed runs + mean time: its whole part
    counts failures, its fraction is time, so no time saving can buy a failure."""
    costs = []
    for r in rows:
        cost = run_cost(r)
        if cost is None:
            return None, f"{r['scenario']} seed {r['seed']}: {r['status']}: {r.get('message') or ''}".strip()
        costs.append(cost)
    if not costs:
        return None, "no runs"
    return sum(f for f, _ in costs) + sum(t for _, t in costs) / len(costs), None


# --- the study --------------------------------------------------------------------------------


@dataclasses.dataclass
class TuneOutcome:
    """What ``tune`` did: the study, the best values, the held-out rows and the report."""

    spec: TuneSpec
    study: Any
    best: dict
    before_cost: Optional[float]
    best_cost: Optional[float]
    held_out: dict  # {"before": rows, "after": rows}
    report: str
    elapsed: float


def _distributions(spec: TuneSpec) -> dict:
    import optuna.distributions as d

    return {p.name: (d.CategoricalDistribution(list(p.choices)) if p.choices is not None
                     else d.FloatDistribution(p.low, p.high, log=p.log)) for p in spec.parameters}


def _open_study(spec: TuneSpec, out: Path, storage: Optional[str], resume: bool):
    import optuna

    db = out / STORAGE
    if storage is None and db.exists() and not resume:
        raise TuneError(str(out), (), f"already holds a tuning study ({STORAGE}); continue it with --resume "
                                      "(resume=True) or choose a new output folder")
    out.mkdir(parents=True, exist_ok=True)
    url = storage or f"sqlite:///{db}"
    signature = [[p.name, p.describe()] for p in spec.parameters]
    probe = optuna.load_study(study_name=spec.name, storage=url) if _has_study(url, spec.name) else None
    existing = len(probe.trials) if probe is not None else 0
    if probe is not None and probe.user_attrs.get("parameters") != signature:
        raise TuneError(str(out), ("parameters",), "the stored study tuned other parameters or ranges "
                                                   f"({probe.user_attrs.get('parameters')}); use a new output folder")
    # Reseeded by the trial count, so an interrupted-and-resumed study is as reproducible as a straight one.
    sampler = optuna.samplers.TPESampler(seed=spec.sampler_seed + existing, n_startup_trials=min(8, spec.trials),
                                         multivariate=True, constant_liar=True)
    study = optuna.create_study(study_name=spec.name, storage=url, direction="minimize", sampler=sampler,
                                load_if_exists=True)
    study.set_user_attr("parameters", signature)
    return study


def _has_study(url: str, name: str) -> bool:
    import optuna

    try:
        return any(s.study_name == name for s in optuna.get_all_study_summaries(storage=url))
    except Exception:  # a fresh database
        return False


def _requeue_interrupted(study) -> int:
    """Trials left running by an interrupted session: failed, and their values queued again
    (their finished runs are in the journal and are not run twice)."""
    import optuna

    stale = [t for t in study.trials if t.state == optuna.trial.TrialState.RUNNING]
    for t in stale:
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)
        study.enqueue_trial(t.params, user_attrs={"requeued_from": t.number}, skip_if_exists=False)
    return len(stale)


def tune(spec: Any, out: str | os.PathLike, *, resume: bool = False, trials: Optional[int] = None,
         workers: Optional[int] = None, client: Any = None, storage: Optional[str] = None,
         progress: Optional[bool] = False, say: Callable[[str], None] = lambda s: None) -> TuneOutcome:
    """Tunes the spec's parameters on its training set, then runs the held-out set with the
    defaults and with the best values; writes ``OUT/report.md`` and ``OUT/best.json``.

    ``trials``: the total number of trials (default: the spec's). Raises SweepInterrupted on
    Ctrl-C (the finished trials and runs are kept; ``resume=True`` continues).

    >>> from swarmnav.tuning import tune
    >>> spec = {"parameters": {"alpha_trapped": [0.5, 1.5]},
    ...         "train": {"traps": {"families": ["v"], "layouts": [0]}},
    ...         "held_out": {"traps": {"families": ["v"], "layouts": [1]}}}
    >>> t = tune(spec, "runs/tune-example", trials=1, workers=0)   # trial 0: the defaults
    >>> t.best, t.held_out["before"][0]["scenario"]
    ({'alpha_trapped': 1.0}, 'trap-v-1')
    """
    import time

    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    if not isinstance(spec, TuneSpec):
        spec = load_tune_spec(spec) if isinstance(spec, (str, os.PathLike)) else parse_tune_spec(spec)
    total = spec.trials if trials is None else trials
    out = Path(out)
    started = time.perf_counter()
    study = _open_study(spec, out, storage, resume)
    requeued = _requeue_interrupted(study)
    if requeued:
        say(f"resuming: {requeued} interrupted trial(s) queued again")
    if not study.trials:
        study.enqueue_trial(dict(spec.defaults), user_attrs={"defaults": True})
    distributions = _distributions(spec)

    def finished() -> int:
        return sum(1 for t in study.trials if t.state.is_finished() and "requeued" not in t.user_attrs
                   and not (t.state == optuna.trial.TrialState.FAIL and _was_requeued(study, t.number)))

    while finished() < total:
        asked = [study.ask(distributions) for _ in range(min(spec.batch, total - finished()))]
        variants = {variant_name(t.params): t.params for t in asked}
        say(f"trials {asked[0].number}-{asked[-1].number}: {len(asked)} x {len(_plan_size(spec.train))} runs")
        rows = evaluate(spec.train, variants, out / "train", workers=workers, client=client, progress=progress)
        for t in asked:
            name = variant_name(t.params)
            value, why = trial_value(rows[name])
            t.set_user_attr("variant", name)
            t.set_user_attr("train_success", aggregate(rows[name])["rate"])
            if value is None:
                t.set_user_attr("failure", why)
                study.tell(t, state=optuna.trial.TrialState.FAIL)
                say(f"  trial {t.number} failed: {why}")
            else:
                study.tell(t, value)
                say(f"  trial {t.number}: cost {value:.4f}, training success "
                    f"{100 * aggregate(rows[name])['rate']:.0f} %")

    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if not complete:
        raise TuneError(str(out), (), "no trial finished; see the failures in the study")
    best_trial = study.best_trial
    best = {p.name: best_trial.params[p.name] for p in spec.parameters}
    before = [t for t in complete if t.user_attrs.get("defaults")]
    before_cost = before[0].value if before else None
    say(f"held-out set: defaults and the best values (trial {best_trial.number}), "
        f"{len(_plan_size(spec.held_out))} runs each")
    rows = evaluate(spec.held_out, {variant_name(spec.defaults): spec.defaults, variant_name(best): best},
                    out / "held_out", workers=workers, client=client, progress=progress)
    held = {"before": rows[variant_name(spec.defaults)], "after": rows[variant_name(best)]}
    report = report_markdown(spec, study, best, before_cost, best_trial.value, held)
    from .. import atomic

    atomic.write_bytes(out / "report.md", report.encode())
    atomic.write_json(out / "best.json", {"study": spec.name, "trial": best_trial.number, "cost": best_trial.value,
                                          "defaults_cost": before_cost, "parameters": best,
                                          "set": [f"controller.{k}={v}" for k, v in best.items()]})
    return TuneOutcome(spec=spec, study=study, best=best, before_cost=before_cost, best_cost=best_trial.value,
                       held_out=held, report=report, elapsed=time.perf_counter() - started)


def _was_requeued(study, number: int) -> bool:
    return any(t.user_attrs.get("requeued_from") == number for t in study.trials)
