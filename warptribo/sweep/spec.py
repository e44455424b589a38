"""Sweep files: which scene to run over which parameter values.

A sweep file ``sweeps/NAME.toml``::

    [sweep]
    description = "load and friction of the inclined slider over speed and film ratio"
    scene = "inclined_slider"     # a scene name (see `warptribo list`) or a scene TOML path
    preset = "ci"                 # optional: the scene's default preset
    device = "cpu"                # optional: cpu, cuda or cuda:N (cuda: one GPU per worker)
    mode = "product"              # optional: "product" (every combination) or "zip" (i-th with i-th)
    zip = [["a", "b"]]            # optional, product mode: groups of parameters zipped together
    workers = 2                   # optional: default worker count of the local cluster
    warmup = true                 # optional: run the first point alone (fills the Warp kernel cache)

    [fixed]                       # optional: the same for every point (like --set KEY=VALUE)
    n_nodes = 201

    [parameters]                  # the inputs that vary, in this order
    K = [0.5, 1.0, 2.0]                                        # a list
    speed_m_s = { start = 0.5, stop = 2.0, num = 4 }           # a range, both ends included
    outlet_film_um = { start = 1, stop = 100, step = 33 }      # a stepped range (stop if it lands)
    viscosity_Pa_s = { start = 1e-3, stop = 1, num = 4, log = true }   # a log range
    length_mm = { start = 1, stop = 100, per_decade = 3, log = true }  # log range by density

    [plots]                       # optional (see warptribo.sweep.plots)
    y = ["load_per_width_N_m"]    # summary values to plot (default: the numeric ones that vary)
    x = "speed_m_s"               # default: the first parameter
    series = "K"                  # 2-D: one line per value (default: the second parameter)
    log_x = true                  # default: true when x is a log range
    log_y = false
    map = true                    # 2-D product: also a colour map over the grid

Values are coerced to the scene parameter's declared type (``1`` becomes ``1.0`` for a
float parameter, ``2.0`` becomes ``2`` for an integer one) and rounded to 12
significant digits, so ids stay stable. Names are checked against the scene's
``Params``; ranges of values are *not* checked here: a point with an out-of-range value
fails on its own (recorded with its error) and the other points still run.

The id of a point is a stable hash of the scene name, the preset, the warptribo version
and the complete resolved parameter values (scene base values, preset, fixed and varied
values), so a point is reused exactly when nothing that defines it changed.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import typing
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..params import _base_type, coerce, tomllib

MAX_POINTS = 100_000
MODES = ("product", "zip")
_SWEEP_KEYS = ("description", "scene", "preset", "device", "mode", "zip", "workers", "warmup", "name")
_TOP_KEYS = ("sweep", "fixed", "parameters", "plots")
_RANGE_KEYS = ("start", "stop", "num", "step", "per_decade", "log", "values")
_PLOT_KEYS = ("y", "x", "series", "log_x", "log_y", "map")


def sweep_dirs() -> list[Path]:
    """Folders searched for sweep files by name, in order: ``$WARPTRIBO_SWEEPS``
    (os.pathsep-separated), the installed package data ``warptribo/_sweeps`` and the
    repository's ``sweeps/`` folder."""
    here = Path(__file__).resolve().parent.parent
    dirs = []
    if os.environ.get("WARPTRIBO_SWEEPS"):
        dirs += [Path(p) for p in os.environ["WARPTRIBO_SWEEPS"].split(os.pathsep) if p]
    dirs += [here / "_sweeps", here.parent / "sweeps"]
    return [d for d in dirs if d.is_dir()]


def list_sweeps() -> list[Path]:
    """Sweep files found by name (first of each name wins)."""
    seen: dict[str, Path] = {}
    for d in sweep_dirs():
        for p in sorted(d.glob("*.toml")):
            seen.setdefault(p.stem, p)
    return [seen[k] for k in sorted(seen)]


def find_sweep(name: str) -> Path:
    """A sweep file by path or by name (``hopper_wall_mu`` -> ``sweeps/hopper_wall_mu.toml``)."""
    p = Path(name)
    if p.is_file():
        return p
    stem = p.name[:-5] if p.name.endswith(".toml") else p.name
    if p.parent == Path("."):
        for d in sweep_dirs():
            cand = d / f"{stem}.toml"
            if cand.is_file():
                return cand
    known = ", ".join(s.stem for s in list_sweeps()) or "(none found)"
    raise InputError(f"sweep: {name!r} is neither a sweep file nor a known sweep; allowed: {known}")


@dataclass(frozen=True)
class Axis:
    """One varied parameter: its values and how they were given."""

    name: str
    values: tuple
    log: bool = False        # a log range (plots use a log axis)
    kind: str = "list"       # list | range | step | log range


@dataclass(frozen=True)
class Point:
    index: int               # position in the sweep (table order)
    inputs: dict             # the varied parameters of this point
    overrides: dict          # fixed + varied: what `warptribo run --set` would get
    values: dict             # complete resolved parameter values (base -> preset -> overrides)
    point_id: str


@dataclass(frozen=True)
class PlotSpec:
    y: tuple = ()
    x: str | None = None
    series: str | None = None
    log_x: bool | None = None
    log_y: bool = False
    map: bool = True


@dataclass(frozen=True)
class SweepSpec:
    name: str
    path: Path | None
    scene: str
    preset: str
    device: str
    mode: str
    axes: tuple
    zip_groups: tuple = ()
    fixed: dict = field(default_factory=dict)
    plots: PlotSpec = PlotSpec()
    description: str = ""
    workers: int | None = None
    warmup: bool = True
    version: str = ""
    _points: tuple = ()

    @property
    def parameter_names(self) -> list[str]:
        return [a.name for a in self.axes]

    def axis(self, name: str) -> Axis:
        return next(a for a in self.axes if a.name == name)

    def points(self) -> list[Point]:
        return list(self._points)

    def to_dict(self) -> dict:
        """Plain description (written to DIR/sweep.json)."""
        return {"name": self.name, "file": str(self.path) if self.path else None, "scene": self.scene,
                "preset": self.preset, "device": self.device, "mode": self.mode,
                "zip": [list(g) for g in self.zip_groups], "fixed": self.fixed,
                "parameters": {a.name: {"values": list(a.values), "log": a.log, "kind": a.kind} for a in self.axes},
                "warptribo_version": self.version, "n_points": len(self._points),
                "points": [{"index": p.index, "point_id": p.point_id, "inputs": p.inputs} for p in self._points]}


# ---------------------------------------------------------------------------------------------- parsing


def _where(path) -> str:
    return f" (in {path})" if path else ""


def _num(where: str, v, what: str = "a number"):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"{where}: expected {what}, got {v!r}")
    return v


def _round(v):
    """Round floats to 12 significant digits (stable ids, readable tables); leave the rest."""
    if isinstance(v, float) and math.isfinite(v) and v != 0.0:
        return float(f"{v:.12g}")
    if isinstance(v, list):
        return [_round(x) for x in v]
    return v


def _range_values(where: str, spec: dict) -> tuple[list, bool, str]:
    unknown = sorted(set(spec) - set(_RANGE_KEYS))
    if unknown:
        raise InputError(f"{where}.{unknown[0]}: unknown key; allowed: {', '.join(_RANGE_KEYS)}")
    if "values" in spec:
        extra = sorted(set(spec) - {"values", "log"})
        if extra:
            raise InputError(f"{where}.{extra[0]}: not allowed beside 'values'")
        vals = spec["values"]
        if not isinstance(vals, list):
            raise InputError(f"{where}.values: expected a list, got {vals!r}")
        return list(vals), bool(spec.get("log", False)), "list"
    for k in ("start", "stop"):
        if k not in spec:
            raise InputError(f"{where}.{k}: required for a range (give start, stop and one of num, step, per_decade)")
    start, stop = _num(f"{where}.start", spec["start"]), _num(f"{where}.stop", spec["stop"])
    log = spec.get("log", False)
    if not isinstance(log, bool):
        raise InputError(f"{where}.log: expected true or false, got {log!r}")
    given = [k for k in ("num", "step", "per_decade") if k in spec]
    if len(given) != 1:
        raise InputError(f"{where}: give exactly one of num, step, per_decade (got {', '.join(given) or 'none'})")
    how = given[0]
    if log and (start <= 0 or stop <= 0):
        bad = "start" if start <= 0 else "stop"
        raise InputError(f"{where}.{bad}: a log range needs start > 0 and stop > 0, got {spec[bad]!r}")
    if how == "num":
        n = spec["num"]
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise InputError(f"{where}.num: expected an integer >= 1, got {n!r}")
        if n == 1:
            vals = [float(start)]
        elif log:
            a, b = math.log10(start), math.log10(stop)
            vals = [10.0 ** (a + (b - a) * k / (n - 1)) for k in range(n)]
            vals[0], vals[-1] = float(start), float(stop)
        else:
            vals = [start + (stop - start) * k / (n - 1) for k in range(n)]
            vals[-1] = stop
        if all(isinstance(x, int) for x in (start, stop)) and not log and \
                all(float(v).is_integer() for v in vals):
            vals = [int(round(v)) for v in vals]
        return vals, log, "log range" if log else "range"
    if how == "per_decade":
        if not log:
            raise InputError(f"{where}.per_decade: only for log ranges (add log = true)")
        pd = spec["per_decade"]
        if isinstance(pd, bool) or not isinstance(pd, (int, float)) or not pd > 0:
            raise InputError(f"{where}.per_decade: expected a number > 0, got {pd!r}")
        a, b = math.log10(start), math.log10(stop)
        n = int(math.floor(abs(b - a) * pd + 1e-9)) + 1
        vals = [10.0 ** (a + math.copysign(k / pd, b - a)) for k in range(n)]
        vals[0] = float(start)
        return vals, True, "log range"
    step = _num(f"{where}.step", spec["step"])
    if log:
        raise InputError(f"{where}.step: not for log ranges (use num or per_decade)")
    if step == 0 or (stop - start) * step < 0:
        raise InputError(f"{where}.step: must be nonzero and point from start to stop, got {step!r}")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    vals = [start + k * step for k in range(n)]
    if not all(isinstance(x, int) for x in (start, stop, step)):
        vals = [float(v) for v in vals]
    return vals, False, "step"


def _field_types(params_cls) -> dict:
    hints = typing.get_type_hints(params_cls)
    return {f.name: _base_type(hints.get(f.name, typing.Any)) for f in dataclasses.fields(params_cls)}


def _canon(params_cls, types: dict, where: str, name: str, value):
    """Coerce a sweep value to the declared type of the parameter (InputError names ``where``)."""
    try:
        v = coerce(params_cls, name, value)
    except InputError as exc:
        msg = str(exc)
        if msg.startswith(f"{name}: "):
            msg = msg[len(name) + 2:]
        raise InputError(f"{where}: {msg}") from exc
    if types.get(name) is int and isinstance(v, float) and v.is_integer():
        v = int(v)
    return _round(v)


def point_id(scene: str, preset: str, version: str, values: dict) -> str:
    """Stable 12-hex-digit id of a point: sha256 of scene, preset, version and all values."""
    blob = json.dumps({"scene": scene, "preset": preset, "version": version, "values": values},
                      sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def parse_sweep(data: dict, path: Path | None = None, name: str | None = None) -> SweepSpec:
    """Validate a parsed sweep file and expand its points (InputError names the field)."""
    from .. import __version__
    from ..runner import check_device
    from ..scene import load_scene

    w = _where(path)
    if not isinstance(data, dict):
        raise InputError(f"sweep: expected a table{w}")
    for k in data:
        if k not in _TOP_KEYS:
            raise InputError(f"{k}: unknown table of a sweep file; allowed: "
                             f"{', '.join('[' + t + ']' for t in _TOP_KEYS)}{w}")
    head = data.get("sweep")
    if not isinstance(head, dict):
        raise InputError(f"sweep: the file needs a [sweep] table with at least scene = \"...\"{w}")
    for k in head:
        if k not in _SWEEP_KEYS:
            raise InputError(f"sweep.{k}: unknown key; allowed: {', '.join(_SWEEP_KEYS)}{w}")
    scene_name = head.get("scene")
    if not isinstance(scene_name, str) or not scene_name:
        raise InputError(f"sweep.scene: required, a scene name (see `warptribo list`) or a scene file{w}")
    if path is not None and scene_name.endswith(".toml") and not Path(scene_name).is_absolute():
        rel = Path(path).parent / scene_name
        if rel.is_file():
            scene_name = str(rel)
    if scene_name.endswith(".toml") and Path(scene_name).is_file():
        scene_name = str(Path(scene_name).resolve())     # workers may run elsewhere
    try:
        scene = load_scene(scene_name)
    except InputError as exc:
        raise InputError(f"sweep.{exc}{w}") from exc
    preset = head.get("preset", scene.default_preset)
    if not isinstance(preset, str) or preset not in scene.preset_names():
        raise InputError(f"sweep.preset: {preset!r} is not a preset of scene {scene.name}; "
                         f"allowed: {', '.join(scene.preset_names())}{w}")
    device = head.get("device", "cpu")
    try:
        check_device(device if isinstance(device, str) else "")
    except InputError as exc:
        raise InputError(f"sweep.{exc}{w}") from exc
    mode = head.get("mode", "product")
    if mode not in MODES:
        raise InputError(f"sweep.mode: {mode!r} is not allowed; allowed: {', '.join(map(repr, MODES))}{w}")
    workers = head.get("workers")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError(f"sweep.workers: expected an integer >= 1, got {workers!r}{w}")
    warmup = head.get("warmup", True)
    if not isinstance(warmup, bool):
        raise InputError(f"sweep.warmup: expected true or false, got {warmup!r}{w}")
    description = head.get("description", "")
    if not isinstance(description, str):
        raise InputError(f"sweep.description: expected a string, got {description!r}{w}")
    sweep_name = head.get("name") or name or (Path(path).stem if path else scene.name)
    if not isinstance(sweep_name, str):
        raise InputError(f"sweep.name: expected a string, got {sweep_name!r}{w}")

    params_cls = scene.module().Params
    types = _field_types(params_cls)
    allowed = ", ".join(types)

    fixed_raw = data.get("fixed", {})
    if not isinstance(fixed_raw, dict):
        raise InputError(f"fixed: expected a table of parameter = value{w}")
    fixed = {}
    for k, v in fixed_raw.items():
        if k not in types:
            raise InputError(f"fixed.{k}: unknown parameter of scene {scene.name}; allowed: {allowed}{w}")
        fixed[k] = _canon(params_cls, types, f"fixed.{k}", k, v)

    par_raw = data.get("parameters")
    if not isinstance(par_raw, dict) or not par_raw:
        raise InputError(f"parameters: the sweep needs a [parameters] table with at least one parameter "
                         f"to vary (name = [values] or a range){w}")
    axes = []
    for k, spec in par_raw.items():
        where = f"parameters.{k}"
        if k not in types:
            raise InputError(f"{where}: unknown parameter of scene {scene.name}; allowed: {allowed}{w}")
        if k in fixed:
            raise InputError(f"{where}: also in [fixed]; a parameter is either fixed or varied{w}")
        if isinstance(spec, list):
            vals, log, kind = list(spec), False, "list"
        elif isinstance(spec, dict):
            try:
                vals, log, kind = _range_values(where, spec)
            except InputError as exc:
                raise InputError(f"{exc}{w}") from exc
        else:
            raise InputError(f"{where}: expected a list of values or a range table "
                             f"{{ start = .., stop = .., num = .. }}, got {spec!r}{w}")
        if not vals:
            raise InputError(f"{where}: needs at least one value{w}")
        vals = [_canon(params_cls, types, f"{where}[{i}]", k, v) for i, v in enumerate(vals)]
        axes.append(Axis(k, tuple(vals), log, kind))
    names = [a.name for a in axes]

    zip_raw = head.get("zip", [])
    groups: list[tuple] = []
    if mode == "zip":
        if zip_raw:
            raise InputError(f"sweep.zip: only in product mode (mode = \"zip\" already zips every parameter){w}")
        groups = [tuple(names)]
    else:
        if not isinstance(zip_raw, list) or not all(isinstance(g, list) for g in zip_raw):
            raise InputError(f"sweep.zip: expected a list of lists of parameter names, got {zip_raw!r}{w}")
        used = set()
        for gi, g in enumerate(zip_raw):
            if len(g) < 2:
                raise InputError(f"sweep.zip[{gi}]: a zipped group needs at least two parameters, got {g!r}{w}")
            for n in g:
                if n not in names:
                    raise InputError(f"sweep.zip[{gi}]: {n!r} is not in [parameters]; allowed: {', '.join(names)}{w}")
                if n in used:
                    raise InputError(f"sweep.zip[{gi}]: {n!r} is in more than one zipped group{w}")
                used.add(n)
            groups.append(tuple(g))
    for gi, g in enumerate(groups):
        lens = {n: len(next(a for a in axes if a.name == n).values) for n in g}
        if len(set(lens.values())) > 1:
            where = "sweep.mode" if mode == "zip" else f"sweep.zip[{gi}]"
            raise InputError(f"{where}: zipped parameters need the same number of values; got "
                             + ", ".join(f"{n}: {m}" for n, m in lens.items()) + w)

    # expand: each factor is a zipped group or a single parameter, in the order of [parameters]
    factors, seen = [], set()
    for n in names:
        if n in seen:
            continue
        g = next((g for g in groups if n in g), (n,))
        seen.update(g)
        ax = [next(a for a in axes if a.name == m) for m in g]
        factors.append([dict(zip(g, combo)) for combo in zip(*(a.values for a in ax))])
    count = math.prod(len(f) for f in factors)
    if count > MAX_POINTS:
        raise InputError(f"parameters: {count} points; a sweep has at most {MAX_POINTS}{w}")

    plots = _parse_plots(data.get("plots", {}), names, w)

    points, ids = [], {}
    for i, combo in enumerate(itertools.product(*factors)):
        inputs = {}
        for part in combo:
            inputs.update(part)
        inputs = {n: inputs[n] for n in names}
        overrides = {**fixed, **inputs}
        values = scene.values(preset, overrides)
        pid = point_id(scene.name, preset, __version__, values)
        if pid in ids:
            raise InputError(f"parameters: points {ids[pid]} and {i} are the same run ({inputs}); "
                             f"remove the repeated value{w}")
        ids[pid] = i
        points.append(Point(i, inputs, overrides, values, pid))
    return SweepSpec(name=sweep_name, path=Path(path) if path else None, scene=scene_name, preset=preset,
                     device=device, mode=mode, axes=tuple(axes), zip_groups=tuple(groups if mode != "zip" else ()),
                     fixed=fixed, plots=plots, description=description, workers=workers, warmup=warmup,
                     version=__version__, _points=tuple(points))


def _parse_plots(raw, names: list[str], w: str) -> PlotSpec:
    if not isinstance(raw, dict):
        raise InputError(f"plots: expected a table{w}")
    for k in raw:
        if k not in _PLOT_KEYS:
            raise InputError(f"plots.{k}: unknown key; allowed: {', '.join(_PLOT_KEYS)}{w}")
    y = raw.get("y", [])
    if isinstance(y, str):
        y = [y]
    if not isinstance(y, list) or not all(isinstance(v, str) for v in y):
        raise InputError(f"plots.y: expected a list of summary value names, got {y!r}{w}")
    for k in ("x", "series"):
        v = raw.get(k)
        if v is not None and v not in names:
            raise InputError(f"plots.{k}: {v!r} is not in [parameters]; allowed: {', '.join(names)}{w}")
    for k in ("log_x", "log_y", "map"):
        if k in raw and not isinstance(raw[k], bool):
            raise InputError(f"plots.{k}: expected true or false, got {raw[k]!r}{w}")
    return PlotSpec(y=tuple(y), x=raw.get("x"), series=raw.get("series"), log_x=raw.get("log_x"),
                    log_y=raw.get("log_y", False), map=raw.get("map", True))


def load_sweep(name_or_path: str | Path) -> SweepSpec:
    """Read and validate a sweep file given by path or by name."""
    path = find_sweep(str(name_or_path))
    try:
        data = tomllib.loads(Path(path).read_text())
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"sweep: {path} is not valid TOML ({exc})") from exc
    return parse_sweep(data, path)
