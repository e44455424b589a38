"""Parameter sweeps: many ordinary scene runs, on a local or a remote Dask cluster.

A sweep file (``sweeps/NAME.toml``, see :mod:`warptribo.sweep.spec` and
``docs/sweeps.md``) names a scene, a preset and the parameters to vary. Each point of
the sweep is one :func:`warptribo.runner.run_scene` call whose results land in
``DIR/points/<point-id>/``; the sweep writes one table of inputs and summary values
(:mod:`~warptribo.sweep.table`) and plots for 1-D and 2-D sweeps
(:mod:`~warptribo.sweep.plots`). :mod:`~warptribo.sweep.runner` runs the points on
``dask.distributed`` (the optional ``sweep`` extra); the other modules need only numpy.
"""

from .spec import Axis, Point, SweepSpec, find_sweep, list_sweeps, load_sweep, parse_sweep, sweep_dirs

__all__ = ["Axis", "Point", "SweepSpec", "find_sweep", "list_sweeps", "load_sweep", "parse_sweep",
           "sweep_dirs", "run_sweep"]


def run_sweep(*args, **kwargs):
    """See :func:`warptribo.sweep.runner.run_sweep` (imported lazily: it needs dask.distributed)."""
    from .runner import run_sweep as _run

    return _run(*args, **kwargs)
