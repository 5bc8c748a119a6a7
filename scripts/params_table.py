#!/usr/bin/env python3
"""Prints the Markdown tables of every controller kind's parameters from the engine's registry.

    python scripts/params_table.py                # every kind (the tables of docs/controller.md)
    python scripts/params_table.py --kind orca    # one kind's table

The paper's table leaves out the priority weights: they follow as their own table (event x
alpha beta gamma delta, in order of precedence).
"""
import argparse

from swarmnav import _core

WEIGHTS = ("alpha", "beta", "gamma", "delta")


def parameter_rows(params) -> None:
    print("| name | default | unit | range | meaning |")
    print("|---|---|---|---|---|")
    for p in params:
        d = p["default"]
        default = f"{d:g}" if isinstance(d, float) else str(d).lower()
        if p["kind"] in ("float", "int"):
            rng = f"[{p['min']:g}, {p['max']:g}]"
        elif p["kind"] == "choice":
            rng = " / ".join(p["choices"])
        else:
            rng = "true / false"
        print(f"| `{p['name']}` | {default} | {p['unit']} | {rng} | {p['description']} |")


def kind_table(kind: str) -> None:
    params = _core.controller_parameters(kind)
    weights = {p["name"]: p["default"] for p in params if p["name"].split("_")[0] in WEIGHTS}
    if not params:
        print("(no parameters)")
    else:
        parameter_rows([p for p in params if p["name"] not in weights])
    if weights:  # the paper's priority table: one row per event
        print()
        print("| precedence | event | α | β | γ | δ |")
        print("|---|---|---|---|---|---|")
        for i, e in enumerate(_core.controller_event_names(kind)):
            print(f"| {i + 1} | `{e}` | " + " | ".join(f"{weights[f'{w}_{e}']:g}" for w in WEIGHTS) + " |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kind", choices=_core.controller_kinds(), help="one controller kind (default: every kind)")
    kind = ap.parse_args().kind
    if kind:
        kind_table(kind)
        return
    for k, name in enumerate(_core.controller_kinds()):
        if k:
            print()
        print(f"### `{name}`")
        print()
        print(_core.controller_description(name) + ".")
        print()
        kind_table(name)


if __name__ == "__main__":
    main()
