"""Compact frames in results.h5 for replay and plots.

    /frames/time            (F,)        float64   simulated time [s]
    /frames/positions       (F, N, 3)   float32   [m]
    /frames/speed           (F, N)      float32   |v| [m/s]
    /frames/omega           (F, N)      float32   |w| [rad/s]
    /frames/active          (F, N)      uint8
    /frames/pp_offsets      (F + 1,)    int64     slices into the pair lists below
    /frames/pp_pairs        (P, 2)      int32     touching particle pairs i < j
    /frames/pp_force        (P,)        float32   normal force [N]
    /frames/pw_offsets      (F + 1,)    int64
    /frames/pw_particle     (Q,)        int32
    /frames/pw_point        (Q, 3)      float32   contact point on the wall [m]
    /frames/pw_force        (Q,)        float32   normal force [N]
    /frames/wall_active     (F, W)      uint8
    /model/radius (N,), /model/wall_vertices (W, 4, 3) (NaN-padded), /model/wall_names

Datasets are chunked one frame at a time so memory stays bounded on long runs.
"""

from __future__ import annotations

import json

import numpy as np


class FrameWriter:
    def __init__(self, writer, sim, container, resume_count: int | None = None):
        self.h5 = writer.h5
        self.sim = sim
        n, nw = sim.n, len(container.walls)
        g = self.h5.require_group("frames")
        model = self.h5.require_group("model")
        if "radius" not in model:
            model.create_dataset("radius", data=sim.radius_host.astype(np.float32))
            verts = np.full((nw, 4, 3), np.nan, np.float32)
            for k, w in enumerate(container.walls):
                verts[k, :len(w.vertices)] = np.asarray(w.vertices)
            model.create_dataset("wall_vertices", data=verts)
            model.attrs["wall_names"] = json.dumps([w.name for w in container.walls])
            model.attrs["container"] = container.kind

        def ds(name, shape, dtype, chunk):
            if name in g:
                return g[name]
            return g.create_dataset(name, shape=(0,) + shape, maxshape=(None,) + shape, dtype=dtype,
                                    chunks=(chunk,) + shape, compression="gzip", compression_opts=1)

        self.time = ds("time", (), "f8", 256)
        self.pos = ds("positions", (n, 3), "f4", 1)
        self.speed = ds("speed", (n,), "f4", 1)
        self.omega = ds("omega", (n,), "f4", 1)
        self.active = ds("active", (n,), "u1", 1)
        self.wall_active = ds("wall_active", (nw,), "u1", 256)
        self.pp_pairs = ds("pp_pairs", (2,), "i4", 65536)
        self.pp_force = ds("pp_force", (), "f4", 65536)
        self.pw_particle = ds("pw_particle", (), "i4", 65536)
        self.pw_point = ds("pw_point", (3,), "f4", 65536)
        self.pw_force = ds("pw_force", (), "f4", 65536)
        for name in ("pp_offsets", "pw_offsets"):
            if name not in g:
                g.create_dataset(name, data=np.zeros(1, np.int64), maxshape=(None,), chunks=(256,))
        self.pp_off, self.pw_off = g["pp_offsets"], g["pw_offsets"]
        if resume_count is not None:
            self._truncate(resume_count)

    @property
    def count(self) -> int:
        return self.time.shape[0]

    def _truncate(self, n: int) -> None:
        pp_end, pw_end = int(self.pp_off[n]), int(self.pw_off[n])
        for d in (self.time, self.pos, self.speed, self.omega, self.active, self.wall_active):
            d.resize(n, axis=0)
        for d in (self.pp_pairs, self.pp_force):
            d.resize(pp_end, axis=0)
        for d in (self.pw_particle, self.pw_point, self.pw_force):
            d.resize(pw_end, axis=0)
        self.pp_off.resize(n + 1, axis=0)
        self.pw_off.resize(n + 1, axis=0)

    @staticmethod
    def _append(d, data):
        k = d.shape[0]
        d.resize(k + len(data), axis=0)
        if len(data):
            d[k:] = data

    def write(self, t: float, bands=None) -> None:
        sim = self.sim
        f = self.count
        self._append(self.time, np.array([t]))
        self._append(self.pos, sim.positions()[None].astype(np.float32))
        self._append(self.speed, np.linalg.norm(sim.velocities(), axis=1)[None].astype(np.float32))
        self._append(self.omega, np.linalg.norm(sim.angular_velocities(), axis=1)[None].astype(np.float32))
        self._append(self.active, sim.active_mask()[None].astype(np.uint8))
        self._append(self.wall_active, sim.wall_active()[None].astype(np.uint8))
        pc = sim.particle_contacts()
        self._append(self.pp_pairs, np.c_[pc["i"], pc["j"]].astype(np.int32))
        self._append(self.pp_force, pc["normal_force"].astype(np.float32))
        wc = sim.wall_contacts()
        self._append(self.pw_particle, wc["particle"].astype(np.int32))
        self._append(self.pw_point, wc["point"].astype(np.float32))
        self._append(self.pw_force, np.linalg.norm(wc["normal_force"], axis=1).astype(np.float32))
        self._append(self.pp_off, np.array([self.pp_off[f] + len(pc["i"])]))
        self._append(self.pw_off, np.array([self.pw_off[f] + len(wc["particle"])]))

    def snapshot_plot(self, path, n_panels: int = 4) -> None:
        """Flow pattern in a slab through the middle (|y| < 1.5 d) at a few times: initial-height
        bands, speed and angular speed."""
        from ..plotting import figure

        bands = self.h5["arrays"]["bands"][...] if "arrays" in self.h5 and "bands" in self.h5["arrays"] else None
        if bands is None or len(bands) == 0:
            return
        times = self.time[...]
        t_open = None
        for k in range(len(times)):
            if not self.wall_active[k].all():
                t_open = k
                break
        start = max((t_open or 0) - 1, 0)
        picks = np.unique(np.linspace(start, len(times) - 1, n_panels).astype(int))
        r = self.h5["model"]["radius"][...]
        rows = (("band", None), ("|v| [m/s]", self.speed), ("|w| [rad/s]", self.omega))
        vmax = {k: max(float(np.max(ds[int(i)])) for i in picks) or 1.0 for k, ds in rows if ds is not None}
        with figure(path, len(rows), len(picks), size=(3.0 * len(picks), 4.2 * len(rows)),
                    sharex=True, sharey=True) as (fig, axes):
            axes = np.asarray(axes).reshape(len(rows), len(picks))   # one frame: a single column
            for col, k in enumerate(picks):
                x = self.pos[k]
                sel = (np.abs(x[:, 1]) < 3 * r.max()) & (self.active[k] > 0)
                for row, (label, ds) in enumerate(rows):
                    ax = axes[row, col]
                    if ds is None:   # initial-height bands, dark and light as in the thesis figures
                        colors = np.where(bands[sel] % 2 == 0, "#303030", "#d0d0d0")
                        ax.scatter(x[sel, 0], x[sel, 2], s=4, c=colors, edgecolors="none")
                    else:
                        sc = ax.scatter(x[sel, 0], x[sel, 2], s=4, c=ds[k][sel], cmap="viridis",
                                        vmin=0, vmax=vmax[label], edgecolors="none")
                        if col == len(picks) - 1:
                            fig.colorbar(sc, ax=ax, label=label, shrink=0.8)
                    ax.set_aspect("equal")
                    if row == 0:
                        ax.set_title(f"t = {times[k]:.2f} s")
                    if row == len(rows) - 1:
                        ax.set_xlabel("x [m]")
                axes[0, 0].set_ylabel("z [m]  (slab |y| < 1.5 d)")
