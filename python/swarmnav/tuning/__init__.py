"""Automatic tuning of controller parameters with optuna, on a training set, judged on a held-out set.

A tune spec (YAML or a dict) names the parameters to move, with their search ranges, and two
sets of runs:

.. code-block:: yaml

    name: tune-traps
    parameters:                       # controller parameter: [low, high], or {low, high, log}
      alpha_trapped: [0.3, 2.0]       #   or {choices: [...]} for a choice or true/false
      gamma_trapped: [1.0, 4.0]
    train:                            # what a trial is scored on
      scenarios: [../scenarios/u-trap.yaml]       # scenario files (globs allowed)
      traps: {families: [u, room], layouts: [0, 1, 2]}   # random traps (swarmnav.traps)
      seeds: 2                        # world seeds 0..1 of every entry (or a list)
      overrides: {groups.*.start.jitter: 0.3}     # optional, as in a sweep
    held_out:                         # never seen by the optimiser; run before and after
      traps: {families: [u, v, nested, room, comb, spiral], layouts: [100, 101]}
      seeds: 2
    trials: 24                        # trials in all (a resumed study runs only the missing ones)
    batch: 4                          # trials evaluated together on the pool
    sampler_seed: 0                   # the TPE sampler's seed

Trial 0 is always the defaults (the "before" on the training set). Every run of a trial is
one sweep run (``swarmnav.sweep``), so trials go to the local process pool or a Dask cluster,
and each trial's runs are a variant named after its parameter values: a resumed study reuses
the finished runs of an interrupted trial from the journal ``OUT/train/rows.jsonl``. The
optuna study lives in ``OUT/study.db`` (SQLite); resuming it continues the same study.

The cost of a trial (minimised) is the number of its runs that failed plus the mean over its
runs of the time the last robot arrived divided by the run's duration (1 for a failed run): the
whole part counts failures and the fraction is time, so the optimiser never trades a success
for speed. A trial whose values make a scenario invalid, or whose runs end in an error, is
recorded as failed and scores nothing.
"""
from .spec import Parameter, TuneError, TuneSpec, load_tune_spec, parse_tune_spec
from .study import TuneOutcome, run_cost, trial_value, tune

__all__ = ["Parameter", "TuneError", "TuneOutcome", "TuneSpec", "load_tune_spec", "parse_tune_spec", "run_cost",
           "trial_value", "tune"]
