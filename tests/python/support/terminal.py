"""A command run with its stderr on a pseudo-terminal, as in an interactive shell: it then shows
its progress bar, which tells from outside how far it is (the Ctrl-C test waits for it)."""
from __future__ import annotations

import fcntl
import os
import pty
import re
import struct
import subprocess
import termios
import threading
import time
from pathlib import Path


class TerminalRun:
    """``args`` started with stderr on a pseudo-terminal (collected by a thread) and stdout into
    ``stdout``; ``finish`` reaps it with its resource usage (CPU time) from the kernel."""

    def __init__(self, args: list, stdout: Path, **popen):
        master, slave = pty.openpty()
        # 100 columns: a terminal of size 0 x 0 (a new pty's) gets an empty progress bar.
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
        with open(stdout, "wb") as out:
            self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=out, stderr=slave, **popen)
        os.close(slave)
        self._chunks: list = []
        self._reader = threading.Thread(target=self._read, args=(master,), daemon=True)
        self._reader.start()

    def _read(self, fd: int) -> None:
        try:
            while True:
                try:
                    chunk = os.read(fd, 1 << 16)
                except OSError:  # EIO: the last writer closed the terminal
                    return
                if not chunk:
                    return
                self._chunks.append(chunk)
        finally:
            os.close(fd)

    def text(self) -> str:
        """Everything written to the terminal so far (line ends as written to a file)."""
        return b"".join(self._chunks).decode("utf-8", "replace").replace("\r\n", "\n")

    def steps_shown(self, total: int) -> int:
        """The highest step count the progress bar has shown (``N/total``), 0 before any."""
        return max((int(n) for n in re.findall(rf"(\d+)/{total}\b", self.text())), default=0)

    def finish(self, timeout: float) -> tuple:
        """(exit code, CPU seconds the process used in all) once it ends; AssertionError after
        ``timeout`` s (then it is killed)."""
        deadline = time.monotonic() + timeout
        while True:
            pid, status, usage = os.wait4(self.proc.pid, os.WNOHANG)
            if pid:
                self.proc.returncode = code = os.waitstatus_to_exitcode(status)
                self._reader.join(timeout=10)
                return code, usage.ru_utime + usage.ru_stime
            if time.monotonic() > deadline:
                self.proc.kill()
                self.proc.wait()
                raise AssertionError(f"still running {timeout:g} s later; output:\n{self.text()[-2000:]}")
            time.sleep(0.02)
