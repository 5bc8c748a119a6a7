#!/usr/bin/env python3
"""Prints the Markdown tables of controller parameters and priority weights from the engine.

    python scripts/params_table.py                # the tables at the end of docs/controller.md
    python scripts/params_table.py --kind orca    # one comparison method's table (same page)
"""
import argparse

from swarmnav import _core


def kind_table(kind: str) -> None:
    print("| name | default | unit | range | meaning |")
    print("|---|---|---|---|---|")
    for p in _core.controller_parameters(kind):
        d = p["default"]
        default = f"{d:g}" if isinstance(d, float) else str(d).lower()
        if p["kind"] in ("float", "int"):
            rng = f"[{p['min']:g}, {p['max']:g}]"
        elif p["kind"] == "choice":
            rng = " / ".join(p["choices"])
        else:
            rng = "true / false"
        print(f"| `{p['name']}` | {default} | {p['unit']} | {rng} | {p['description']} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kind", default="paper", help="a controller kind (default: the paper controller)")
    kind = ap.parse_args().kind
    if kind != "paper":
        kind_table(kind)
        return
    params = _core.controller_parameters()
    print("| name | default | unit | range | meaning |")
    print("|---|---|---|---|---|")
    for p in params:
        if p["name"].split("_")[0] in ("alpha", "beta", "gamma", "delta"):
            continue
        d = p["default"]
        default = f"{d:g}" if isinstance(d, float) else str(d).lower()
        if p["kind"] == "float":
            rng = f"[{p['min']:g}, {p['max']:g}]"
        elif p["kind"] == "choice":
            rng = " / ".join(p["choices"])
        else:
            rng = "true / false"
        print(f"| `{p['name']}` | {default} | {p['unit']} | {rng} | {p['description']} |")
    print()
    weights = {p["name"]: p["default"] for p in params}
    print("| precedence | event | α | β | γ | δ |")
    print("|---|---|---|---|---|---|")
    for i, e in enumerate(_core.controller_event_names()):
        print(f"| {i + 1} | `{e}` | " + " | ".join(f"{weights[f'{w}_{e}']:g}" for w in ("alpha", "beta", "gamma", "delta"))
              + " |")


if __name__ == "__main__":
    main()
