"""Imports the compiled engine, with a useful message when it was not built."""
try:
    from . import _core  # noqa: F401
except ImportError as exc:  # pragma: no cover - only without a build
    raise ImportError(
        "swarmnav's C++ engine (swarmnav._core) is missing: build and install the package with "
        "`pip install .` from the repository root (needs the Debian packages libeigen3-dev, "
        f"libbox2d-dev; see README.md). Original error: {exc}"
    ) from exc

core = _core
