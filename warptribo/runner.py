"""Run a scene: parameters -> model -> results folder.

A scene's runner module provides a frozen dataclass ``Params`` and a function
``run(params, ctx) -> dict`` returning the scene's named results (flat JSON; an
optional ``physics_added`` list names physics the run switched on beyond the scene
file's ``physics``, and is merged into it). The runner writes series/arrays/plots
through ``ctx.writer``; this module adds the common summary fields and turns failures
into a kept, marked results folder.
"""

from __future__ import annotations

import re
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from . import __version__
from .errors import InputError, SimulationError
from .params import as_dict
from .progress import Progress
from .results import ResultsWriter, jsonable
from .scene import Scene, load_scene

_DEVICE_RE = re.compile(r"^(cpu|cuda|cuda:\d+)$")


def check_device(device: str) -> str:
    if not _DEVICE_RE.match(device or ""):
        raise InputError(f"device: {device!r} is not allowed; allowed: cpu, cuda, cuda:N")
    return device


@dataclass
class RunContext:
    scene: Scene
    preset: str
    device: str
    out_dir: Path
    writer: ResultsWriter
    quiet: bool = False
    options: dict = field(default_factory=dict)   # extra CLI options (resume, view, record, ...)
    # objects with on_frame(frames, index): told each time a scene stores a frame (live viewer,
    # recorder); they must return quickly and never change the simulation
    observers: list = field(default_factory=list)

    def progress(self, total: float, desc: str | None = None, unit: str = "") -> Progress:
        return Progress(total, desc or self.scene.name, unit=unit, enabled=not self.quiet)

    def plot_path(self, name: str) -> Path:
        return self.writer.plot_path(name)


def _recorded_preset(out_dir: Path) -> str | None:
    try:
        import h5py

        with h5py.File(out_dir / "results.h5", "r") as h5:
            return str(h5["parameters"].attrs["preset"])
    except (OSError, KeyError):
        return None


def default_out_dir(scene: str, preset: str) -> Path:
    return Path("runs") / f"{Path(scene).stem}-{preset}"


def run_scene(name: str, preset: str | None = None, device: str = "cpu", out_dir=None,
              overrides: dict | None = None, quiet: bool = False, options: dict | None = None,
              observers: list | None = None) -> dict:
    """Run a scene and return its summary (also written to ``out_dir/summary.json``).

    Raises :class:`InputError` for bad input (nothing is written) and
    :class:`SimulationError` when the run fails mid-way (what was written is kept,
    and ``summary.json`` says ``status: failed`` with the message).
    """
    check_device(device)
    scene = load_scene(name)
    options = dict(options or {})
    if preset is None and options.get("resume") and out_dir:
        preset = _recorded_preset(Path(out_dir))   # resume the preset the run was started with
    preset = preset or scene.default_preset
    params = scene.build_params(preset, overrides)
    module = scene.module()
    out_dir = Path(out_dir) if out_dir else default_out_dir(scene.name, preset)
    resume = bool(options.get("resume"))
    writer = ResultsWriter(out_dir, mode="a" if resume else "w")
    ctx = RunContext(scene, preset, device, out_dir, writer, quiet, options, list(observers or []))
    head = {"scene": scene.name, "preset": preset, "device": device,
            "warptribo_version": __version__, "physics": list(scene.physics)}
    writer.parameters({**as_dict(params), "scene": scene.name, "preset": preset, "device": device})
    t0 = time.perf_counter()
    try:
        results = module.run(params, ctx)
    except (SimulationError, InputError) as exc:
        writer.flush()
        writer.summary({**head, "status": "failed", "error": str(exc),
                        "wall_time_s": time.perf_counter() - t0})
        writer.close()
        raise
    except Exception as exc:  # an unexpected crash: keep the files, say where it happened
        writer.flush()
        writer.summary({**head, "status": "failed", "error": f"{type(exc).__name__}: {exc}",
                        "traceback": traceback.format_exc()[-4000:], "wall_time_s": time.perf_counter() - t0})
        writer.close()
        raise SimulationError(f"{scene.name} crashed: {type(exc).__name__}: {exc} "
                              f"(partial results kept in {out_dir})") from exc
    # a scene may switch on physics beyond its scene file's list (an option of the run)
    head["physics"] += list(results.pop("physics_added", ()))
    summary = jsonable({**head, "status": "ok", "wall_time_s": time.perf_counter() - t0, **results})
    writer.summary(summary)
    writer.close()
    return summary
