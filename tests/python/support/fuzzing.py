"""What the fuzz tests share: their Hypothesis profiles and the ways they mangle a document
(a scenario, a sweep spec, a run folder's JSON) and its YAML or JSON text.

Profiles: the normal test run (``swarmnav-fuzz``, a few hundred examples per test) and the long
job (``SWARMNAV_FUZZ=long``: 10,000 examples for the mangled-document tests;
``SWARMNAV_FUZZ_EXAMPLES=N`` sets that count, the other tests take their share of it).
"""
from __future__ import annotations

import math
import os
import warnings

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

# When a test fails, Hypothesis's pytest plugin imports this module (and libcst) to suggest a
# patch; libcst's import warns, and filterwarnings = error then turns the report of a real
# failure into an INTERNALERROR that hides the failing example. Import it now, quietly.
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    try:
        import hypothesis.extra._patching  # noqa: F401
    except ImportError:  # libcst not installed: the plugin then skips the patch
        pass

COMMON = dict(deadline=None, print_blob=True,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])
settings.register_profile("swarmnav-fuzz", max_examples=200, **COMMON)
settings.register_profile("swarmnav-fuzz-long", max_examples=10_000, **COMMON)
FUZZ = os.environ.get("SWARMNAV_FUZZ", "normal")
PROFILE = settings.get_profile("swarmnav-fuzz-long" if FUZZ == "long" else "swarmnav-fuzz")
if os.environ.get("SWARMNAV_FUZZ_EXAMPLES"):
    PROFILE = settings(PROFILE, max_examples=int(os.environ["SWARMNAV_FUZZ_EXAMPLES"]))


def share(fraction: float) -> settings:
    """The profile with ``fraction`` of its examples."""
    return settings(PROFILE, max_examples=max(1, int(PROFILE.max_examples * fraction)))


#: Values of every type a hand-edited or hostile file holds.
JUNK = st.one_of(
    st.none(), st.booleans(), st.text(max_size=12), st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([float("nan"), float("inf"), -float("inf")]),
    st.lists(st.one_of(st.integers(-5, 5), st.floats(allow_nan=True)), max_size=4),
    st.dictionaries(st.text(max_size=6), st.integers(), max_size=2),
    st.sampled_from(["\x1b[2J", "\u202e", "<script>alert(1)</script>", "../../etc/passwd", "1e3", "no", "~"]),
)  # fmt: skip

#: Pieces spliced into YAML text: syntax, YAML 1.1 surprises, anchors, tags, bad characters.
YAML_SPLICES = ["", "\n", ": ", "- ", "{", "]", "\t", "1e3", ".nan", "no", "&a *a", "!!python/object:os.system ",
                "\x00", "<<: *a", "[[[[[[[[", "*b", "\x1b", "? ", "---\n"]
#: Pieces spliced into JSON text.
JSON_SPLICES = ["", "{", "}", "[", "]", ",", ":", '"', "NaN", "Infinity", "-Infinity", "1e999", "null", "\x00",
                "\ud800", "\\u0000", "true", "0" * 400]


def key_paths(node, prefix=()):
    """Every key path into a document (mappings and lists), the root excluded."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield prefix + (k,)
            yield from key_paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield prefix + (i,)
            yield from key_paths(v, prefix + (i,))


def _parent(doc, path):
    node = doc
    for key in path[:-1]:
        node = node[key]
    return node


def mangle(draw, doc, unknown_keys=("nmae", "raduis", "colour", "seeds", "Count", "grid ")) -> None:
    """One to three changes to ``doc`` in place: a value replaced by junk, a key deleted or
    invented, a value emptied or scaled (by -1, 0, 1e-9, 1e6, 1e300)."""
    for _ in range(draw(st.integers(1, 3))):
        paths = list(key_paths(doc))
        if not paths:
            return
        path = draw(st.sampled_from(paths))
        parent = _parent(doc, path)
        action = draw(st.sampled_from(["junk", "junk", "delete", "unknown-key", "empty", "scale"]))
        if action == "junk":
            parent[path[-1]] = draw(JUNK)
        elif action == "delete":
            del parent[path[-1]]
        elif action == "unknown-key" and isinstance(parent, dict):
            parent[draw(st.sampled_from(unknown_keys))] = draw(JUNK)
        elif action == "empty":
            parent[path[-1]] = draw(st.sampled_from([[], {}, "", 0]))
        elif action == "scale" and isinstance(parent[path[-1]], (int, float)) and not isinstance(parent[path[-1]], bool):
            factor = draw(st.sampled_from([-1, 0, 1e-9, 1e6, 1e300]))
            value = parent[path[-1]] * factor
            parent[path[-1]] = int(value) if isinstance(parent[path[-1]], int) and math.isfinite(value) else value


def garble(draw, text: str, pieces, most: int = 2) -> str:
    """``text`` with up to ``most`` stretches (of up to 12 characters) replaced by ``pieces``."""
    for _ in range(draw(st.integers(0, most))):
        if not text:
            break
        i = draw(st.integers(0, len(text) - 1))
        j = draw(st.integers(i, min(len(text), i + 12)))
        text = text[:i] + draw(st.sampled_from(pieces)) + text[j:]
    return text
