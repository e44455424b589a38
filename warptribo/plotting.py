"""PNG plots with matplotlib's Agg backend (imported lazily: plotting is an edge)."""

from __future__ import annotations

from contextlib import contextmanager


@contextmanager
def figure(path, nrows: int = 1, ncols: int = 1, size=(6.4, 4.2), **kwargs):
    """``with figure(path) as (fig, ax): ...`` saves ``path`` on exit and frees the figure."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(nrows, ncols, figsize=size, **kwargs)
    try:
        yield fig, ax
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
