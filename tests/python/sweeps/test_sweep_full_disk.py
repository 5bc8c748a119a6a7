"""A sweep whose journal cannot be written (a full disk) stops in one line that names the file and
says how to finish; the rows already in the journal are kept and --resume runs the rest."""
import errno
import json
import os
from pathlib import Path

import pytest

from swarmnav import cli

REPO = Path(__file__).resolve().parents[3]


@pytest.mark.parametrize("workers", ["1", "2"])
def test_a_full_disk_under_the_journal_names_it_and_says_resume(tmp_path, monkeypatch, capsys, workers):
    spec = tmp_path / "s.yaml"
    spec.write_text(json.dumps({"scenarios": [str(REPO / "scenarios" / "open-field.yaml")], "seeds": 3}))
    out = tmp_path / "out"
    real_fsync = os.fsync
    journal_syncs = [0]

    def fsync(fd):  # the first journal row goes in; then the disk is full, for the tables too
        name = os.path.basename(os.readlink(f"/proc/self/fd/{fd}"))
        if "rows.jsonl" in name:
            journal_syncs[0] += 1
            if journal_syncs[0] > 1:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        elif "results" in name or "summary" in name:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    argv = ["sweep", str(spec), "--out", str(out), "--workers", workers, "--quiet"]
    assert cli.main(argv) == cli.EXIT_FAILED
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert f"cannot write {out / 'rows.jsonl'}: {os.strerror(errno.ENOSPC)}" in err[0]
    assert err[0].endswith("--resume") and "[Errno" not in err[0]
    monkeypatch.setattr(os, "fsync", real_fsync)  # room again
    assert cli.main(argv + ["--resume"]) == cli.EXIT_OK
    rows = [json.loads(line) for line in (out / "rows.jsonl").read_text().splitlines() if line.strip()]
    assert sorted(r["seed"] for r in rows) == [0, 1, 2]
