#!/usr/bin/env python3
"""Prints the Markdown tables of controller parameters and priority weights from the engine.

    python scripts/params_table.py      # the tables at the end of docs/controller.md
"""
from swarmnav import _core


def main() -> None:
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
