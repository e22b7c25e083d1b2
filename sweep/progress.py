"""A dependency-free progress bar on stderr: redrawn in place on a terminal, a line every
few seconds otherwise (CI logs, Docker)."""

from __future__ import annotations

import sys
import time


def _clock(seconds: float) -> str:
    seconds = int(max(seconds, 0))
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


class Progress:
    def __init__(self, total: int, label: str = "trials", stream=None, every: float = 30.0):
        self.total, self.label = total, label
        self.stream = stream or sys.stderr
        self.tty = getattr(self.stream, "isatty", lambda: False)()
        self.every = every
        self.done = self.failed = 0
        self.started = time.monotonic()
        self._last = 0.0

    def update(self, ok: bool = True, note: str = "") -> None:
        """A trial ended: drawn at once on a terminal, else at most every 5 s."""
        self.done += 1
        self.failed += not ok
        self.draw(note, force=time.monotonic() - self._last >= 5.0)

    def draw(self, note: str = "", force: bool = False) -> None:
        now = time.monotonic()
        final = self.done >= self.total
        if not (self.tty or force or final or now - self._last >= self.every):
            return
        self._last = now
        elapsed = now - self.started
        eta = elapsed / self.done * (self.total - self.done) if self.done else float("nan")
        width = 30
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "-" * (width - filled)
        text = (
            f"[{bar}] {self.done}/{self.total} {self.label}"
            + (f", {self.failed} failed" if self.failed else "")
            + f"  elapsed {_clock(elapsed)}"
            + (f"  eta {_clock(eta)}" if self.done and not final else "")
            + (f"  {note}" if note else "")
        )
        if self.tty:
            self.stream.write("\r" + text[:150].ljust(150) + ("\n" if final else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
