"""One-sided planar walls: convex polygons with 3 or 4 vertices.

The active side is given by the right-hand rule: vertices counter-clockwise seen
from the side the particles are on, so the normal ``(v1 - v0) x (v2 - v0)`` points
into the particles' space. A particle feels a wall only while its centre is on that
side; behind a wall nothing is felt. Walls can be switched on and off at given
times (an outlet is a wall switched off when the discharge starts).

Coplanar walls share a *group*: a particle gets at most one contact per group, the
nearest (the closest point of a union of polygons is the nearest of their closest
points), so a flat bottom tiled from several polygons acts as one plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class Wall:
    name: str
    vertices: tuple          # 3 or 4 (x, y, z) points, counter-clockwise seen from the active side
    on_time: float = 0.0     # s: the wall acts for on_time <= t < off_time
    off_time: float = math.inf

    def __post_init__(self):
        v = np.asarray(self.vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] not in (3, 4):
            raise InputError(f"wall {self.name}: vertices must be 3 or 4 points (x, y, z), got shape {v.shape}")
        if not np.all(np.isfinite(v)):
            raise InputError(f"wall {self.name}: vertices must be finite")
        nrm = np.cross(v[1] - v[0], v[2] - v[0])
        size = max(np.ptp(v, axis=0).max(), 1e-300)
        if np.linalg.norm(nrm) < 1e-12 * size * size:
            raise InputError(f"wall {self.name}: vertices are collinear (zero area)")
        nrm = nrm / np.linalg.norm(nrm)
        if v.shape[0] == 4:
            if abs(np.dot(v[3] - v[0], nrm)) > 1e-9 * size:
                raise InputError(f"wall {self.name}: the 4 vertices are not coplanar")
        k = v.shape[0]
        for a in range(k):
            e1, e2 = v[(a + 1) % k] - v[a], v[(a + 2) % k] - v[(a + 1) % k]
            if np.dot(np.cross(e1, e2), nrm) <= 1e-12 * size * size:
                raise InputError(f"wall {self.name}: polygon is not convex or not counter-clockwise about its normal")
        if not (self.off_time > self.on_time >= 0.0):
            raise InputError(f"wall {self.name}: need 0 <= on_time < off_time, got {self.on_time}, {self.off_time}")

    @property
    def normal(self) -> np.ndarray:
        v = np.asarray(self.vertices, dtype=float)
        nrm = np.cross(v[1] - v[0], v[2] - v[0])
        return nrm / np.linalg.norm(nrm)

    @property
    def area(self) -> float:
        v = np.asarray(self.vertices, dtype=float)
        a = 0.5 * np.linalg.norm(np.cross(v[1] - v[0], v[2] - v[0]))
        if len(v) == 4:
            a += 0.5 * np.linalg.norm(np.cross(v[2] - v[0], v[3] - v[0]))
        return float(a)

    def at(self, on_time: float | None = None, off_time: float | None = None) -> "Wall":
        return Wall(self.name, self.vertices, self.on_time if on_time is None else on_time,
                    self.off_time if off_time is None else off_time)


def coplanar_groups(walls: list[Wall], tol: float = 1e-9) -> np.ndarray:
    """Group id per wall: walls with the same plane and the same active side share one."""
    groups = np.full(len(walls), -1, dtype=np.int32)
    planes = []
    for k, w in enumerate(walls):
        n = w.normal
        d = float(np.dot(n, np.asarray(w.vertices[0], dtype=float)))
        scale = max(1.0, abs(d))
        for g, (n2, d2) in enumerate(planes):
            if np.linalg.norm(n - n2) < tol and abs(d - d2) < tol * scale:
                groups[k] = g
                break
        else:
            planes.append((n, d))
            groups[k] = len(planes) - 1
    return groups


def quad(name: str, a, b, c, d, **kw) -> Wall:
    return Wall(name, (tuple(a), tuple(b), tuple(c), tuple(d)), **kw)


def plane_square(name: str, center, half: float, up=(0, 0, 1), **kw) -> Wall:
    """A square wall of half-width ``half`` centred at ``center`` facing ``up`` (axis-aligned up only)."""
    cx, cy, cz = center
    up = tuple(float(u) for u in up)
    if up == (0.0, 0.0, 1.0):
        pts = [(cx - half, cy - half, cz), (cx + half, cy - half, cz), (cx + half, cy + half, cz), (cx - half, cy + half, cz)]
    elif up == (0.0, 0.0, -1.0):
        pts = [(cx - half, cy - half, cz), (cx - half, cy + half, cz), (cx + half, cy + half, cz), (cx + half, cy - half, cz)]
    else:
        raise InputError("up: only (0, 0, 1) and (0, 0, -1) are supported by plane_square")
    return Wall(name, tuple(pts), **kw)


def box(lo, hi, names=("x_lo", "x_hi", "y_lo", "y_hi", "bottom", "top"), open_top: bool = True) -> list[Wall]:
    """Inward-facing walls of an axis-aligned box [lo, hi]."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    walls = [
        quad(names[0], (x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)),   # normal +x
        quad(names[1], (x1, y0, z0), (x1, y0, z1), (x1, y1, z1), (x1, y1, z0)),   # normal -x
        quad(names[2], (x0, y0, z0), (x0, y0, z1), (x1, y0, z1), (x1, y0, z0)),   # normal +y
        quad(names[3], (x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)),   # normal -y
        quad(names[4], (x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)),   # normal +z
    ]
    if not open_top:
        walls.append(quad(names[5], (x0, y0, z1), (x0, y1, z1), (x1, y1, z1), (x1, y0, z1)))
    return walls


def closest_points(wall: Wall, pts: np.ndarray) -> np.ndarray:
    """Closest points of the polygon to each of ``pts`` (N, 3), vectorised on the host."""
    pts = np.asarray(pts, float)
    v = np.asarray(wall.vertices, float)
    n = wall.normal
    q = pts - np.outer((pts - v[0]) @ n, n)
    inside = np.ones(len(pts), bool)
    best = np.full(len(pts), np.inf)
    out = q.copy()
    k = len(v)
    cands = []
    for a in range(k):
        p0, p1 = v[a], v[(a + 1) % k]
        inside &= (np.cross(p1 - p0, q - p0) @ n) >= 0
        e = p1 - p0
        t = np.clip(((pts - p0) @ e) / (e @ e), 0.0, 1.0)
        cands.append(p0 + t[:, None] * e)
    for c in cands:
        d2 = np.einsum("ij,ij->i", pts - c, pts - c)
        better = (~inside) & (d2 < best)
        best = np.where(better, d2, best)
        out[better] = c[better]
    return out
