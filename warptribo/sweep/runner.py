"""Run the points of a sweep on ``dask.distributed``.

Each point is one ordinary :func:`warptribo.runner.run_scene` call on a Dask worker;
its ``summary.json``, ``results.h5`` and plots land in ``DIR/points/<point-id>/`` and
the client records it in ``DIR/points/<point-id>/point.json`` (inputs, status, error,
summary). After every finished point the client rewrites ``DIR/table.csv`` (and
``table.parquet``) atomically, so an interrupted sweep always leaves a consistent table;
points not finished yet are listed as ``pending``.

Where the points run
--------------------
- **No scheduler given** (the embedded default): a local cluster — a Dask scheduler and
  N worker processes (a Nanny each, one thread each), all listening on 127.0.0.1 only.
  No dashboard unless ``dashboard="127.0.0.1:8787"`` is asked for (needs bokeh).
  CPU runs: N = ``workers`` (or the sweep file's ``workers``, else the number of cores).
  GPU runs (device ``cuda``/``cuda:N``): one worker per GPU; worker *i* is started with
  ``CUDA_VISIBLE_DEVICES=<GPU i>`` and the worker resource ``GPU=1``, so inside it the
  GPU is ``cuda:0`` and points run with device ``cuda``. The GPUs are ``gpus`` (e.g.
  ``[0, 2]``), else ``cuda:N``'s N, else ``$CUDA_VISIBLE_DEVICES``, else all that
  ``nvidia-smi -L`` lists; more workers than GPUs is an InputError.
- **A scheduler address** (``tcp://host:8786``): a Client to that running scheduler.
  The workers must run the same warptribo version (checked before any point is
  submitted), see the same scene files, and see ``DIR`` under the same absolute path
  (a shared file system) for the per-point results; the table and ``point.json`` are
  written by this client in any case. With device ``cuda`` and workers that declare a
  ``GPU`` resource (``dask worker ADDR --nthreads 1 --resources GPU=1`` with one
  ``CUDA_VISIBLE_DEVICES`` per worker, or ``dask cuda worker``), every point asks for
  ``GPU=1``; without such workers the points are sent anyway and each runs on its
  worker's ``cuda:0`` (a warning says so).

Points on one worker process run one at a time (a process-wide lock: pyplot and
Warp's module loading are not thread-safe), so a worker with several threads still
runs one point at a time; start workers with ``--nthreads 1``.

Warp kernels
------------
Workers of the local cluster inherit ``WARP_CACHE_PATH`` (or ``warp_cache``) from this
process; without it Warp's default per-user kernel cache is used, which all processes
of one user on one machine share. ``warp_cache`` is also set on remote workers before
their first point (if Warp is not yet initialised there). With ``warmup`` (default) the
first point runs alone before the others are submitted, so a cold cache is filled once
rather than every worker compiling the same kernels at the same time.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..results import jsonable, write_json
from .spec import Point, SweepSpec, load_sweep
from .table import build_rows, write_table

_POINT_LOCK = threading.Lock()


def default_sweep_dir(name: str) -> Path:
    return Path("runs") / f"sweep-{name}"


# ------------------------------------------------------------------------------------------ on a worker


def _worker_info() -> dict:
    from .. import __version__

    return {"version": __version__, "host": socket.gethostname(), "pid": os.getpid(),
            "python": sys.version.split()[0], "cuda_visible_devices": os.environ.get("CUDA_VISIBLE_DEVICES"),
            "warp_cache_path": os.environ.get("WARP_CACHE_PATH")}


def _ignore_sigint() -> bool:
    """Local workers leave Ctrl-C to the client (which cancels, writes the table, closes)."""
    import signal

    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        return True
    except ValueError:   # not the main thread of the worker process
        return False


def run_point(task: dict) -> dict:
    """Run one point (on a Dask worker). Never raises for a failed point: returns a record
    ``{status: ok|failed, error, error_type, summary, wall_s, worker}``."""
    from ..errors import InputError as _InputError
    from ..errors import SimulationError
    from ..runner import run_scene

    if task.get("warp_cache") and not os.environ.get("WARP_CACHE_PATH"):
        os.environ["WARP_CACHE_PATH"] = task["warp_cache"]
    out = Path(task["out_dir"])
    rec = {"status": "failed", "error": None, "error_type": None, "summary": None,
           "worker": f"{socket.gethostname()}:{os.getpid()}",
           "cuda_visible_devices": os.environ.get("CUDA_VISIBLE_DEVICES")}
    with _POINT_LOCK:
        t0 = time.time()
        rec["started"] = t0
        try:
            rec["summary"] = run_scene(task["scene"], task["preset"], task["device"], out, task["overrides"],
                                       quiet=True, options=task.get("options") or {})
            rec["status"] = "ok"
        except _InputError as exc:
            rec.update(error=str(exc), error_type="InputError")
        except SimulationError as exc:
            rec.update(error=str(exc), error_type="SimulationError")
        except Exception as exc:  # noqa: BLE001 - recorded, the sweep goes on
            rec.update(error=f"{type(exc).__name__}: {exc}", error_type=type(exc).__name__)
        rec["wall_s"] = time.time() - t0
    if rec["status"] != "ok" and (out / "summary.json").is_file():
        try:
            rec["summary"] = json.loads((out / "summary.json").read_text())
        except (OSError, ValueError):
            pass
    return rec


# ------------------------------------------------------------------------------------------ clusters


def _gpu_list(device: str, gpus) -> list[str]:
    if gpus:
        return [str(g).strip() for g in gpus if str(g).strip()]
    if device.startswith("cuda:"):
        return [device.split(":", 1)[1]]
    env = os.environ.get("CUDA_VISIBLE_DEVICES")
    if env is not None and env.strip():
        return [g.strip() for g in env.split(",") if g.strip()]
    try:
        out = subprocess.run(["nvidia-smi", "-L"], capture_output=True, text=True, timeout=30).stdout
        found = [str(i) for i, line in enumerate(out.splitlines()) if line.startswith("GPU ")]
    except (OSError, subprocess.SubprocessError):
        found = []
    if found:
        return found
    raise InputError(f"device: {device!r} but no GPU found here (nvidia-smi lists none); "
                     "give --gpus, run on cpu, or use --scheduler with GPU workers")


def local_cluster(workers: int | None = None, device: str = "cpu", gpus=None, dashboard: str | None = None,
                  warp_cache: str | None = None, silence_logs: int | None = None):
    """A SpecCluster on 127.0.0.1: one Nanny-managed, single-threaded worker process per
    CPU worker or per GPU (see the module docstring)."""
    import logging

    import psutil
    from distributed import Nanny, Scheduler, SpecCluster

    gpu = device.startswith("cuda")
    if gpu:
        ids = _gpu_list(device, gpus)
        n = workers or len(ids)
        if n > len(ids):
            raise InputError(f"--workers: {n} workers but {len(ids)} GPU(s) ({', '.join(ids)}); "
                             "GPU runs take one GPU per worker")
        ids = ids[:n]
    else:
        n = workers or os.cpu_count() or 1
        ids = []
    if n < 1:
        raise InputError(f"--workers: expected an integer >= 1, got {n}")
    if dashboard is not None and ":" not in str(dashboard):
        raise InputError(f"--dashboard: {dashboard!r}; give HOST:PORT (e.g. 127.0.0.1:8787)")
    env = {}
    cache = warp_cache or os.environ.get("WARP_CACHE_PATH")
    if cache:
        env["WARP_CACHE_PATH"] = str(cache)
    mem = int(psutil.virtual_memory().total / n)
    level = logging.WARNING if silence_logs is None else silence_logs
    scheduler = {"cls": Scheduler, "options": {"host": "127.0.0.1", "port": 0, "dashboard": dashboard is not None,
                                               "dashboard_address": dashboard or "127.0.0.1:0"}}
    specs = {}
    for i in range(n):
        wenv = dict(env)
        opts = {"host": "127.0.0.1", "nthreads": 1, "dashboard": False, "dashboard_address": None,
                "memory_limit": mem, "silence_logs": max(level, logging.ERROR), "name": f"warptribo-{i}"}
        if gpu:
            wenv["CUDA_VISIBLE_DEVICES"] = ids[i]
            opts["resources"] = {"GPU": 1}
        opts["env"] = wenv
        specs[f"warptribo-{i}"] = {"cls": Nanny, "options": opts}
    return SpecCluster(scheduler=scheduler, workers=specs, silence_logs=level, name="warptribo-sweep")


@contextmanager
def connect(scheduler: str | None = None, workers: int | None = None, device: str = "cpu", gpus=None,
            dashboard: str | None = None, warp_cache: str | None = None, timeout_s: float = 300.0):
    """``with connect(...) as client``: a Client to ``scheduler`` or to a new local cluster,
    closed (cluster and worker processes too) on exit."""
    from distributed import Client

    if scheduler:
        try:
            client = Client(scheduler, timeout="30s")
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler: cannot connect to {scheduler!r} ({exc})") from exc
        try:
            if workers:
                client.wait_for_workers(workers, timeout=timeout_s)
            yield client
        finally:
            client.close()
        return
    cluster = local_cluster(workers, device, gpus, dashboard, warp_cache)
    try:
        client = Client(cluster)
        try:
            client.run(_ignore_sigint)
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def check_workers(client, version: str) -> dict:
    """Every worker must import warptribo at this client's version (InputError otherwise)."""
    try:
        infos = client.run(_worker_info)
    except (ImportError, AttributeError) as exc:
        raise InputError(f"--scheduler: the workers cannot run warptribo ({type(exc).__name__}: {exc}); "
                         "install the same warptribo on every worker") from exc
    if not infos:
        raise InputError("--scheduler: the cluster has no workers; start some (dask worker ADDRESS --nthreads 1)")
    bad = {a: i["version"] for a, i in infos.items() if i["version"] != version}
    if bad:
        addr, v = next(iter(bad.items()))
        raise InputError(f"--scheduler: worker {addr} runs warptribo {v}, this client {version}; "
                         "install the same version on every worker")
    return infos


# ------------------------------------------------------------------------------------------ progress


class SweepProgress:
    """``sweep NAME [####....] 7/20 points · 1 failed · 2 running · 3 skipped · 12 s, eta 30 s`` on stderr.

    On a terminal one line is redrawn; otherwise a line is printed whenever a point finishes."""

    def __init__(self, name: str, total: int, skipped: int, enabled: bool = True, stream=None):
        self.name, self.total, self.skipped = name, total, skipped
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self.ok = self.failed = self.running = 0
        self._last = 0.0
        self._last_counts = None
        self._width = 0

    def line(self) -> str:
        finished = self.skipped + self.ok + self.failed
        frac = finished / self.total if self.total else 1.0
        width = 24
        fill = int(round(frac * width))
        el = time.perf_counter() - self.t0
        new = self.ok + self.failed
        left = self.total - finished
        eta = f", eta {el / new * left:.0f} s" if new and left else ""
        return (f"sweep {self.name} [{'#' * fill}{'.' * (width - fill)}] {finished}/{self.total} points "
                f"· {self.ok + self.skipped} done · {self.failed} failed · {self.running} running "
                f"· {self.skipped} skipped · {el:.0f} s{eta}")

    def draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        counts = (self.ok, self.failed)
        if self.tty:
            if not force and now - self._last < 0.2:
                return
            self._last = now
            line = self.line()[:200]
            self._width = max(self._width, len(line))
            self.stream.write("\r" + line.ljust(self._width))
        else:   # logs: one line each time a point finishes
            if counts == self._last_counts:
                return
            self.stream.write(self.line() + "\n")
        self._last_counts = counts
        self.stream.flush()

    def note(self, text: str) -> None:
        """A message above the bar (failed points)."""
        if not self.enabled:
            return
        if self.tty:
            self.stream.write("\r" + " " * self._width + "\r")
        self.stream.write(text + "\n")
        self.stream.flush()
        if self.tty:
            self.draw(force=True)

    def close(self) -> None:
        if self.enabled:
            self.draw(force=True)
            if self.tty:
                self.stream.write("\n")
                self.stream.flush()


# ------------------------------------------------------------------------------------------ the sweep


@dataclass
class SweepResult:
    spec: SweepSpec
    out_dir: Path
    records: dict                       # point_id -> record (ok and failed points)
    table: dict = field(default_factory=dict)   # {"csv": Path, "parquet": Path}
    plots: list = field(default_factory=list)
    ran: int = 0                        # points run in this call
    skipped: int = 0                    # points already done before this call
    interrupted: bool = False

    @property
    def n_points(self) -> int:
        return len(self.spec.points())

    @property
    def ok(self) -> int:
        return sum(1 for r in self.records.values() if r.get("status") == "ok")

    @property
    def failed(self) -> list[dict]:
        return [r for r in sorted(self.records.values(), key=lambda r: r["index"]) if r.get("status") != "ok"]

    @property
    def incomplete(self) -> list[dict]:
        """Ok points that stopped early on purpose (``complete: false``); the next run continues them."""
        return [r for r in sorted(self.records.values(), key=lambda r: r["index"])
                if r.get("status") == "ok" and (r.get("summary") or {}).get("complete") is False]

    @property
    def pending(self) -> int:
        return self.n_points - len(self.records)


def point_dir(out_dir: Path, p: Point) -> Path:
    return Path(out_dir) / "points" / p.point_id


def _plain(v):
    return json.loads(json.dumps(jsonable(v)))


def read_record(out_dir: Path, p: Point) -> dict | None:
    path = point_dir(out_dir, p) / "point.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def point_state(rec: dict | None, p: Point, spec: SweepSpec) -> str:
    """``done`` (skip), ``failed`` (recorded failure), ``incomplete`` (stopped early: resume) or ``todo``."""
    if not rec or rec.get("point_id") != p.point_id or rec.get("warptribo_version") != spec.version \
            or rec.get("values") != _plain(p.values):
        return "todo"
    if rec.get("status") == "ok":
        if (rec.get("summary") or {}).get("complete") is False:
            return "incomplete"
        return "done"
    return "failed" if rec.get("status") == "failed" else "todo"


@contextmanager
def _dir_lock(out_dir: Path):
    lock = out_dir / ".sweep.lock"
    me = f"{socket.gethostname()} {os.getpid()}"
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                host, pid = lock.read_text().split()
                alive = host == socket.gethostname() and _pid_alive(int(pid))
            except (OSError, ValueError):
                host, pid, alive = "?", "?", False
            if alive or host != socket.gethostname():
                raise InputError(f"--out: {out_dir} is in use by another sweep (host {host}, pid {pid}); "
                                 f"wait for it or remove {lock} if it is gone") from None
            lock.unlink(missing_ok=True)   # stale lock of a process that died
            continue
        with os.fdopen(fd, "w") as fh:
            fh.write(me)
        break
    try:
        yield
    finally:
        lock.unlink(missing_ok=True)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def run_sweep(spec, out_dir=None, *, scheduler: str | None = None, workers: int | None = None, client=None,
              device: str | None = None, gpus=None, retry_failed: bool = True, quiet: bool = False,
              dashboard: str | None = None, warp_cache: str | None = None, warmup: bool | None = None,
              parquet: bool = True, plots: bool = True, stream=None) -> SweepResult:
    """Run every point of ``spec`` (a SweepSpec, or a sweep file name/path) that is not
    done yet, into ``out_dir`` (default ``runs/sweep-NAME``); see the module docstring.

    ``client``: an existing ``distributed.Client`` to use (not closed here); else one to
    ``scheduler`` or to a new local cluster of ``workers`` processes (closed at the end).
    Failed points are recorded and retried by the next call unless ``retry_failed`` is
    false. KeyboardInterrupt cancels what is left, writes the table and re-raises.
    """
    from ..runner import check_device

    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec)
    device = check_device(device or spec.device)
    out_dir = Path(out_dir or default_sweep_dir(spec.name)).resolve()
    (out_dir / "points").mkdir(parents=True, exist_ok=True)
    warmup = spec.warmup if warmup is None else warmup
    points = spec.points()
    names = spec.parameter_names
    with _dir_lock(out_dir):
        for tmp in out_dir.glob(".table.*.tmp"):      # left by a writer killed mid-write
            tmp.unlink(missing_ok=True)
        write_json(out_dir / "sweep.json", {**spec.to_dict(), "device": device})
        if spec.path and Path(spec.path).resolve() != (out_dir / "sweep.toml"):
            shutil.copyfile(spec.path, out_dir / "sweep.toml")
        records, todo, options = {}, [], {}
        for p in points:
            rec = read_record(out_dir, p)
            state = point_state(rec, p, spec)
            if state == "done" or (state == "failed" and not retry_failed):
                records[p.point_id] = rec
            else:
                todo.append(p)
                if state == "incomplete":
                    options[p.point_id] = {"resume": True}
        res = SweepResult(spec, out_dir, records, skipped=sum(1 for r in records.values() if r["status"] == "ok"))
        res.table = write_table(out_dir, points, records, names, parquet)
        prog = SweepProgress(spec.name, len(points), res.skipped, enabled=not quiet, stream=stream)
        for r in res.failed:
            prog.failed += 1
        try:
            if todo:
                if client is not None:
                    _execute(client, spec, todo, out_dir, device, res, prog, options, warp_cache, warmup,
                             parquet, scheduler_given=True)
                else:
                    with connect(scheduler, workers or (None if scheduler else spec.workers), device, gpus,
                                 dashboard, warp_cache) as cl:
                        _execute(cl, spec, todo, out_dir, "cuda" if (device.startswith("cuda") and not scheduler)
                                 else device, res, prog, options, warp_cache, warmup, parquet,
                                 scheduler_given=bool(scheduler))
        except KeyboardInterrupt:
            res.interrupted = True
            raise
        finally:
            prog.running = 0
            prog.close()
            res.table = write_table(out_dir, points, res.records, names, parquet)
            if plots and not res.interrupted:
                from .plots import plot_sweep

                columns, rows = build_rows(points, res.records, names)
                try:
                    res.plots = plot_sweep(spec, columns, rows, out_dir)
                except Exception as exc:  # noqa: BLE001 - a plot never loses the table
                    prog.note(f"sweep {spec.name}: plots failed ({type(exc).__name__}: {exc})")
    return res


def _execute(client, spec: SweepSpec, todo: list[Point], out_dir: Path, device: str, res: SweepResult,
             prog: SweepProgress, options: dict, warp_cache, warmup: bool, parquet: bool,
             scheduler_given: bool) -> None:
    from distributed import as_completed

    infos = check_workers(client, spec.version)
    n_workers = max(1, len(infos))
    resources = None
    if device.startswith("cuda"):
        declared = [w for w in client.scheduler_info().get("workers", {}).values()
                    if (w.get("resources") or {}).get("GPU")]
        if declared:
            resources = {"GPU": 1}
            n_workers = len(declared)
        elif scheduler_given:
            prog.note(f"sweep {spec.name}: no worker declares a GPU resource; each point runs on its "
                      "worker's cuda:0 (start workers with --resources GPU=1 and one CUDA_VISIBLE_DEVICES each)")
    points = [p for p in spec.points()]
    tag = uuid.uuid4().hex[:6]
    live: dict = {}
    ac = as_completed()

    def submit(p: Point):
        task = {"scene": spec.scene, "preset": spec.preset, "device": device, "overrides": p.overrides,
                "out_dir": str(point_dir(out_dir, p)), "options": options.get(p.point_id), "warp_cache": warp_cache}
        f = client.submit(run_point, task, key=f"warptribo-{p.point_id}-{tag}", pure=False, resources=resources)
        live[f.key] = (f, p)
        ac.add(f)

    queue = list(todo)
    held: list[Point] = []
    if warmup and len(queue) > 1 and n_workers > 1:
        submit(queue[0])
        held = queue[1:]
    else:
        for p in queue:
            submit(p)
    try:
        while live:
            prog.running = min(len(live), n_workers)
            if not ac.has_ready():
                prog.draw()
                time.sleep(0.05)
                continue
            for f in ac.next_batch(block=False):
                f_, p = live.pop(f.key)
                prog.running = min(len(live), n_workers)
                rec = _collect(f, p)
                rec.update({"index": p.index, "point_id": p.point_id, "sweep": spec.name, "scene": spec.scene,
                            "preset": spec.preset, "device": device, "warptribo_version": spec.version,
                            "inputs": p.inputs, "overrides": p.overrides, "values": _plain(p.values)})
                rec = _plain(rec)
                pdir = point_dir(out_dir, p)
                pdir.mkdir(parents=True, exist_ok=True)
                write_json(pdir / "point.json", rec)
                res.records[p.point_id] = rec
                res.ran += 1
                if rec["status"] == "ok":
                    prog.ok += 1
                else:
                    prog.failed += 1
                    inputs = ", ".join(f"{k}={v!r}" for k, v in p.inputs.items())
                    prog.note(f"sweep {spec.name}: point {p.index} ({inputs}) failed: {rec['error']}")
                f.release()
            if held and not live:
                for p in held:
                    submit(p)
                held = []
            res.table = write_table(out_dir, points, res.records, spec.parameter_names, parquet)
            prog.running = min(len(live), n_workers)
            prog.draw(force=True)
    finally:
        if live and scheduler_given:   # a local cluster is closed as a whole
            client.cancel([f for f, _ in live.values()])


def _collect(f, p: Point) -> dict:
    """The record of a finished future: its result, or a failed record for a task that
    errored (a worker that died while running it) or was cancelled."""
    try:
        if f.status == "finished":
            return dict(f.result())
        exc = f.exception() if f.status == "error" else None
    except Exception as e:  # noqa: BLE001
        exc = e
    msg = f"{type(exc).__name__}: {exc}" if exc is not None else f"task {f.status}"
    if type(exc).__name__ == "KilledWorker":
        msg = f"the worker process died while running this point ({msg})"
    return {"status": "failed", "error": msg, "error_type": type(exc).__name__ if exc else f.status,
            "summary": None}
