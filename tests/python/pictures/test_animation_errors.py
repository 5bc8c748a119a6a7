"""An MP4 that cannot be written names animation.mp4, never the temporary file ffmpeg wrote
into (``.animation.<random>.mp4``), and leaves neither behind. A stand-in ffmpeg (a shell
script) fails the way the real one does on a full disk: with the name of its output file."""
from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

import swarmnav
from swarmnav.atomic import OutputError
from swarmnav.pictures import animate

REPO = Path(__file__).resolve().parents[3]
TEMPORARY = re.compile(r"\.animation\.\w+\.mp4")


@pytest.fixture(scope="module")
def short_run():
    s = swarmnav.load_scenario(REPO / "scenarios" / "open-field.yaml", overrides=["world.duration=0.6"])
    return swarmnav.run(s, progress=False)


def _fake_ffmpeg(tmp_path: Path, body: str) -> str:
    exe = tmp_path / "ffmpeg"
    exe.write_text("#!/bin/sh\nfor last; do :; done\ncat > /dev/null\n" + body)
    exe.chmod(0o755)
    return str(exe)


@pytest.mark.parametrize("body", [
    'echo "$last: No space left on device" >&2\nexit 1\n',  # as ffmpeg says it
    'echo "[out#0/mp4] Error opening output $last: Permission denied" >&2\nexit 1\n',
])
def test_a_failing_ffmpeg_names_the_final_file(tmp_path, short_run, monkeypatch, body):
    monkeypatch.setattr(animate, "ffmpeg_executable", lambda: _fake_ffmpeg(tmp_path, body))
    out = tmp_path / "run" / "animation.mp4"
    with pytest.raises(OutputError) as info:
        animate.animate(short_run, out, max_frames=3, progress=False)
    text = str(info.value)
    assert str(out) in text and "ffmpeg failed" in text and not TEMPORARY.search(text), text
    assert sorted(p.name for p in out.parent.iterdir()) == []  # no temporary file left


def test_a_failed_rename_names_the_final_file(tmp_path, short_run, monkeypatch):
    monkeypatch.setattr(animate, "ffmpeg_executable", lambda: _fake_ffmpeg(tmp_path, 'echo data > "$last"\n'))
    real = os.replace

    def failing(src, dst):
        if str(dst).endswith("animation.mp4"):
            raise OSError(28, "No space left on device", src, None, dst)
        return real(src, dst)

    monkeypatch.setattr(os, "replace", failing)
    out = tmp_path / "run" / "animation.mp4"
    with pytest.raises(OutputError) as info:
        animate.animate(short_run, out, max_frames=3, progress=False)
    text = str(info.value)
    assert text.endswith(f"cannot write {out}: No space left on device") and not TEMPORARY.search(text), text
    assert sorted(p.name for p in out.parent.iterdir()) == []
