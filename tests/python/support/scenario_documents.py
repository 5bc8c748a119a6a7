"""A small valid scenario document and edited variants of it, for the scenario tests."""
from __future__ import annotations


def base_doc() -> dict:
    return {
        "name": "test",
        "world": {"dt": 0.03, "duration": 60, "seed": 0},
        "groups": [
            {
                "name": "swarm",
                "count": 9,
                "target": [20, 0],
                "start": {"grid": {"center": [0, 0], "spacing": 2, "columns": 3}},
            }
        ],
    }


DELETE = object()


def edited(edits: dict) -> dict:
    """base_doc() with ``{path_tuple: value}`` set (DELETE removes the key)."""
    doc = base_doc()
    for path, value in edits.items():
        node = doc
        for key in path[:-1]:
            node = node.setdefault(key, {}) if isinstance(node, dict) else node[key]
        if value is DELETE:
            del node[path[-1]]
        elif isinstance(node, list) and path[-1] == len(node):
            node.append(value)  # a new list entry
        else:
            node[path[-1]] = value
    return doc
