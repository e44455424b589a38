"""The progress lines off a terminal (logs, CI, batch jobs)."""

import io

from warptribo import progress as P


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_log_lines_at_each_tenth_and_at_least_once_a_minute(monkeypatch):
    """A log gets a line at every tenth of the work, and during a slow stretch (here 3 of 1000
    steps in 200 s) one line a minute, not silence; no line when nothing was updated."""
    clock = Clock()
    monkeypatch.setattr(P.time, "perf_counter", clock)
    out = io.StringIO()
    bar = P.Progress(1000, "case", stream=out)
    for k in range(0, 201):            # 200 fast steps: deciles 0, 1, 2
        clock.t = 0.01 * k
        bar.update(k)
    assert len(out.getvalue().splitlines()) == 3
    for k in range(1, 4):              # three slow steps 50 s apart, then 50 s of nothing
        clock.t = 2.0 + 50.0 * k
        bar.update(200 + k, f"mu {k}")
    lines = out.getvalue().splitlines()
    assert len(lines) == 4 and lines[-1].startswith("case:  20.2% after 102.0s mu 2"), lines
    clock.t = 400.0
    bar.update(1000)
    assert out.getvalue().splitlines()[-1].startswith("case: 100.0% after 400.0s")
