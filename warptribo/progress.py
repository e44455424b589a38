"""A small progress bar on stderr (no dependency).

On a terminal it redraws one line; otherwise (logs, CI) it prints a line at
every tenth of the work and at least once a minute while updates come, so long
runs still show they are alive.
"""

from __future__ import annotations

import sys
import time


class Progress:
    log_interval_s = 60.0     # off a terminal: the longest silence between two lines while updates come

    def __init__(self, total: float, desc: str = "", unit: str = "", enabled: bool = True, stream=None):
        self.total = max(float(total), 1e-300)
        self.desc, self.unit, self.enabled = desc, unit, enabled
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self.done = 0.0
        self._last_draw = 0.0
        self._last_decile = -1

    def update(self, done: float, extra: str = "") -> None:
        """Set the amount done so far (absolute, not an increment)."""
        self.done = float(done)
        if not self.enabled:
            return
        now = time.perf_counter()
        frac = min(max(self.done / self.total, 0.0), 1.0)
        if self.tty:
            if now - self._last_draw < 0.2 and frac < 1.0:
                return
            self._last_draw = now
            width = 30
            fill = int(round(frac * width))
            eta = (now - self.t0) * (1 - frac) / frac if frac > 0 else float("nan")
            line = (f"\r{self.desc} [{'#' * fill}{'.' * (width - fill)}] {100 * frac:5.1f}% "
                    f"elapsed {now - self.t0:6.1f}s eta {eta:6.1f}s {extra}")
            self.stream.write(line[:150])
            self.stream.flush()
        else:
            decile = int(frac * 10)
            if decile > self._last_decile or now - self._last_draw >= self.log_interval_s:
                self._last_decile = max(decile, self._last_decile)
                self._last_draw = now
                self.stream.write(f"{self.desc}: {100 * frac:5.1f}% after {now - self.t0:.1f}s {extra}\n")
                self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()
