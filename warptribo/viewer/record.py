"""Rerun recordings of a results folder: ``warptribo record RESULTS_DIR out.rrd``.

Entities (timelines ``sim_time`` [s, duration] and ``frame`` [sequence] for DEM frames):

* ``world/particles`` — Points3D per frame: positions and radii of the active spheres,
  coloured by speed (viridis, 0 .. 99th percentile over the run);
* ``world/forces/particle_particle`` (blue, centre to centre) and
  ``world/forces/particle_wall`` (red, centre to contact point) — LineStrips3D per frame,
  radius proportional to the normal force (``force_width`` × mean sphere radius at the run's
  largest force); lines below ``force_threshold`` × that force are left out;
* ``world/walls/NAME`` — Mesh3D when a wall is on, cleared when it switches off (the outlet);
* ``plots/kinetic_energy/{translational,rotational}``, ``plots/discharged_mass``,
  ``plots/wall_force/NAME/{normal,friction}`` (magnitudes of the per-wall sums) — Scalars from
  /series/diagnostics;
* ``pressure/wall_profile`` — BarChart per frame: side-wall pressure [kPa] on 2 d strips,
  abscissa strip-centre height [m]; ``pressure/NAME`` the run's averaged profiles (static);
* any other result (lubrication, contact): every 1-D array whose name mentions pressure as
  Scalars ``profiles/PATH`` along the sequence timeline ``node`` (a series, one row per grid
  node; its coordinate, when a same-length ``x_m``/``x`` array sits beside it, also as
  ``profiles/PATH/x_m``) and 2-D ones as a Tensor; every /series table as Scalars along
  ``row``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import colormaps, require
from .data import FrameSource, results_file, wall_profile_for

PP_RGB = (40, 90, 230)
PW_RGB = (220, 40, 40)


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "_-." else "_" for c in name)


def record(results_dir, out_path, *, force_threshold: float = 0.0, force_width: float = 0.4,
           every: int = 1) -> dict:
    """Write ``out_path`` (.rrd) from ``results_dir``; returns counts of what was logged."""
    import h5py

    rr = require("rerun")
    h5path = results_file(results_dir)
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream("warptribo", recording_id=str(Path(results_dir).resolve()))
    rec.save(out_path)
    counts: dict = {}
    with h5py.File(h5path, "r") as h5:
        summ = Path(results_dir) / "summary.json"
        if summ.exists():
            s = json.loads(summ.read_text())
            short = {k: v for k, v in s.items() if not isinstance(v, (list, dict))}
            rec.log("info", rr.TextDocument("\n".join(f"* {k}: {v}" for k, v in short.items()),
                                            media_type="text/markdown"), static=True)
        if "frames" in h5 and "model" in h5:
            counts.update(_record_frames(rr, rec, FrameSource(h5), force_threshold, force_width, every))
        counts.update(_record_series(rr, rec, h5))
        counts.update(_record_profiles(rr, rec, h5))
    rec.flush()
    rec.disconnect()
    return counts


def _record_frames(rr, rec, src: FrameSource, thr: float, width: float, every: int) -> dict:
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    nf = src.n_frames
    frames = list(range(0, nf, max(every, 1)))
    if frames and frames[-1] != nf - 1:
        frames.append(nf - 1)
    # run-wide colour range and force reference, so colours and widths compare across frames
    vmax = 1e-12
    for k in frames:
        a = src.active(k)
        if a.any():
            vmax = max(vmax, float(np.percentile(src.speed(k)[a], 99)))
    fmax = 1e-30
    g = src.g
    if g["pp_force"].shape[0]:
        fmax = max(fmax, float(np.max(g["pp_force"][...])))
    if g["pw_force"].shape[0]:
        fmax = max(fmax, float(np.max(g["pw_force"][...])))
    r_mean = float(np.mean(src.radius))
    prof = wall_profile_for(src)
    polys = src.wall_polygons()
    names = [_safe(n) for n in src.wall_names] or [str(i) for i in range(len(polys))]
    prev_walls = None
    n_pp = n_pw = 0
    for k in frames:
        rec.set_time("sim_time", duration=src.time(k))
        rec.set_time("frame", sequence=k)
        pos = src.positions(k)
        act = src.active(k)
        rec.log("world/particles", rr.Points3D(pos[act], radii=src.radius[act],
                                               colors=colormaps.continuous(src.speed(k)[act], 0.0, vmax)))
        wact = src.wall_active(k)
        for w, poly in enumerate(polys):
            if prev_walls is not None and prev_walls[w] == wact[w]:
                continue
            path = f"world/walls/{names[w]}"
            if wact[w] and len(poly) >= 3:
                tri = np.array([[0, i, i + 1] for i in range(1, len(poly) - 1)], np.uint32)
                rec.log(path, rr.Mesh3D(vertex_positions=poly.astype(np.float32), triangle_indices=tri,
                                        albedo_factor=(150, 160, 175, 110)))
            else:
                rec.log(path, rr.Clear(recursive=False))
        prev_walls = wact
        pairs, fpp = src.pp(k)
        s = fpp >= thr * fmax
        strips = np.stack([pos[pairs[s, 0]], pos[pairs[s, 1]]], axis=1)
        rec.log("world/forces/particle_particle",
                rr.LineStrips3D(strips, radii=width * r_mean * fpp[s] / fmax, colors=PP_RGB))
        n_pp += int(s.sum())
        part, point, fpw = src.pw(k)
        s = fpw >= thr * fmax
        strips = np.stack([pos[part[s]], point[s]], axis=1)
        rec.log("world/forces/particle_wall",
                rr.LineStrips3D(strips, radii=width * r_mean * fpw[s] / fmax, colors=PW_RGB))
        n_pw += int(s.sum())
        z, p = prof(point, fpw)
        rec.log("pressure/wall_profile", rr.BarChart(np.nan_to_num(p / 1e3), abscissa=z, color=(214, 39, 40)))
    for name, arr in src.stored_profiles().items():
        rec.log(f"pressure/{_safe(name)}", rr.BarChart(arr[:, 1] / 1e3, abscissa=arr[:, 0]), static=True)
    return {"frames": len(frames), "particles_per_frame": src.n, "pp_lines": n_pp, "pw_lines": n_pw,
            "walls": len(polys)}


def _record_series(rr, rec, h5) -> dict:
    g = h5.get("series")
    if g is None:
        return {}
    n = 0
    for name in g:
        ds = g[name]
        cols = json.loads(ds.attrs.get("columns", "[]"))
        data = ds[...]
        if data.shape[0] == 0 or not cols:
            continue
        d = {c: data[:, i] for i, c in enumerate(cols)}
        if name == "diagnostics" and "t_s" in d:
            idx = [rr.TimeColumn("sim_time", duration=d["t_s"])]

            def send(path, y, label):
                rec.log(path, rr.SeriesLines(names=label), static=True)
                rec.send_columns(path, indexes=idx, columns=rr.Scalars.columns(scalars=y))

            send("plots/kinetic_energy/translational", d["ke_trans_J"], "KE translational [J]")
            send("plots/kinetic_energy/rotational", d["ke_rot_J"], "KE rotational [J]")
            if "discharged_kg" in d:
                send("plots/discharged_mass", d["discharged_kg"], "discharged mass [kg]")
            walls = [c[:-3] for c in cols if c.endswith("_Nx")]
            for w in walls:
                nrm = np.linalg.norm(np.c_[d[f"{w}_Nx"], d[f"{w}_Ny"], d[f"{w}_Nz"]], axis=1)
                fr = np.linalg.norm(np.c_[d[f"{w}_Fx"], d[f"{w}_Fy"], d[f"{w}_Fz"]], axis=1)
                send(f"plots/wall_force/{_safe(w)}/normal", nrm, f"{w} |normal| [N]")
                send(f"plots/wall_force/{_safe(w)}/friction", fr, f"{w} |friction| [N]")
            n += 1
        else:
            idx = [rr.TimeColumn("row", sequence=np.arange(data.shape[0]))]
            for c in cols:
                rec.send_columns(f"series/{_safe(name)}/{_safe(c)}", indexes=idx,
                                 columns=rr.Scalars.columns(scalars=d[c]))
            n += 1
    return {"series_tables": n}


def _record_profiles(rr, rec, h5) -> dict:
    """Lubrication / contact pressure arrays (DEM's /arrays/pressure are logged with the frames)."""
    g = h5.get("arrays")
    if g is None:
        return {}
    found = []

    def visit(name, obj):
        import h5py

        if isinstance(obj, h5py.Dataset) and "pressure" in name.lower() and not name.startswith("pressure/"):
            found.append((name, obj))

    g.visititems(visit)
    n1 = n2 = 0
    for name, ds in found:
        data = ds[...]
        path = "profiles/" + "/".join(_safe(p) for p in name.split("/"))
        if data.ndim == 1 and len(data) > 1:
            idx = [rr.TimeColumn("node", sequence=np.arange(len(data)))]
            rec.log(path, rr.SeriesLines(names=name.split("/")[-1]), static=True)
            rec.send_columns(path, indexes=idx, columns=rr.Scalars.columns(scalars=data.astype(np.float64)))
            x = _coordinate(g, name, len(data))
            if x is not None:
                rec.send_columns(path + "/x_m", indexes=idx, columns=rr.Scalars.columns(scalars=x))
            n1 += 1
        elif data.ndim == 2 and min(data.shape) > 1:
            rec.log(path, rr.Tensor(data.astype(np.float32)), static=True)
            n2 += 1
    return {"profiles_1d": n1, "fields_2d": n2}


def _coordinate(g, name: str, n: int):
    parts = name.split("/")
    for depth in range(len(parts) - 1, -1, -1):
        base = "/".join(parts[:depth])
        for cand in ("x_m", "x"):
            key = f"{base}/{cand}" if base else cand
            if key in g and g[key].ndim == 1 and g[key].shape[0] == n:
                return g[key][...].astype(np.float64)
    return None


def read_back(path) -> dict[str, dict]:
    """Entities in an .rrd: {entity: {"rows": temporal rows, "static_rows": int, "components":
    set of column names, "chunks": [pyarrow RecordBatch]}} — via rerun's chunk reader."""
    require("rerun")
    from rerun.chunk import RrdReader

    out: dict[str, dict] = {}
    for ch in RrdReader(path).stream().to_chunks():
        e = out.setdefault(ch.entity_path, {"rows": 0, "static_rows": 0, "components": set(), "chunks": []})
        e["static_rows" if ch.is_static else "rows"] += ch.num_rows
        rb = ch.to_record_batch()
        e["components"].update(rb.schema.names)
        e["chunks"].append(rb)
    return out
