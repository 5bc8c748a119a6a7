"""The ``swarmnav tune`` command.

Exit codes as in the other commands: 0 done, 1 the executor failed (trials kept), 2 bad input,
130 interrupted by Ctrl-C, 143 by SIGTERM (finished trials and runs kept; continue with ``--resume``).
"""
from __future__ import annotations

import json

from .common import EXIT_OK
from .sweeps import _add_executor, _executor_argv, _on_executor, _progress, _say, _seeds


def cmd_tune(args) -> int:
    from ..tuning import load_tune_spec, tune

    spec = load_tune_spec(args.spec)
    argv = (["tune", args.spec, "--out", args.out] + (["--trials", str(args.trials)] if args.trials else [])
            + (["--storage", args.storage] if args.storage else []) + _executor_argv(args))

    def work(client, where):
        if not args.quiet:
            _say(f"tuning {spec.name}: {len(spec.parameters)} parameters, {args.trials or spec.trials} trials "
                 f"{where}, into {args.out}")
        return tune(spec, args.out, resume=args.resume, trials=args.trials, client=client, workers=args.workers,
                    storage=args.storage, progress=_progress(args), say=(lambda _: None) if args.quiet else _say)

    code, outcome = _on_executor(args, argv, work,
                                 interrupted="interrupted; finished trials are kept, continue with: {again}",
                                 stopped="tuning stopped: {exc}; finished trials are kept, continue with: {again}")
    if outcome is None:
        return code
    if not args.quiet:
        print(outcome.report, end="")
    print(f"best values: {json.dumps(outcome.best)}; {outcome.elapsed:.1f} s; wrote {args.out}/report.md, "
          f"{args.out}/best.json (use them with: "
          + " ".join(f"--set controller.{k}={v}" for k, v in outcome.best.items()) + ")")
    return EXIT_OK


def register(subparsers) -> None:
    """Adds ``tune`` to the ``swarmnav`` command line."""
    p = subparsers.add_parser(
        "tune", help="tune controller parameters with optuna on a training set; report a held-out set",
        description="Tune the parameters a tune spec names (optuna, TPE) on its training runs, on a local "
                    "process pool or a Dask cluster, then run its held-out set with the defaults and with the "
                    "best values. The study lives in OUT/study.db: Ctrl-C keeps it, --resume continues it.")
    p.add_argument("spec", metavar="TUNE.yaml", help="the tune spec (see docs/tuning.md)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--trials", type=_seeds, default=None, metavar="N",
                   help="trials in all, the defaults' trial included (default: the spec's trials:)")
    p.add_argument("--storage", default=None, metavar="URL",
                   help="an optuna storage URL instead of OUT/study.db (e.g. a shared database)")
    _add_executor(p)
    p.set_defaults(func=cmd_tune)
