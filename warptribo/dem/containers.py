"""Containers built from one-sided polygon walls: pyramidal hopper, silo with a hopper
bottom, flat-bottomed silo. All have a square cross-section centred on the z axis, the
outlet (a square wall switched off when the discharge starts) at z = 0.

Each builder returns a :class:`Container`: the walls (normals pointing inwards), which
of them form the bottom, the inclined and the vertical walls, and a test for whether a
sphere lies entirely inside (used to place the initial lattice).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .walls import Wall, closest_points


@dataclass
class Container:
    kind: str
    walls: list[Wall]
    outlet: str                     # name of the outlet wall
    bottom: list[str]               # horizontal walls (outlet included)
    inclined: list[str]
    vertical: list[str]
    height: float                   # top of the walls [m]
    outlet_width: float
    width: float                    # cross-section at the top [m]
    hopper_height: float = 0.0      # height of the inclined section [m]
    half_width_at: object = None    # z -> half width of the cross-section
    info: dict = field(default_factory=dict)

    def inside(self, pts: np.ndarray, radius: float, clearance: float = 1e-9) -> np.ndarray:
        """Spheres of ``radius`` centred at ``pts`` touch no wall (outlet closed) and lie below the top."""
        pts = np.asarray(pts, float)
        ok = (pts[:, 2] <= self.height - radius) & (pts[:, 2] >= radius)
        for w in self.walls:
            c = closest_points(w, pts)
            front = (pts - np.asarray(w.vertices[0])) @ w.normal > 0
            ok &= front & (np.linalg.norm(pts - c, axis=1) >= radius * (1 + clearance))
        return ok

    def wall(self, name: str) -> Wall:
        for w in self.walls:
            if w.name == name:
                return w
        raise KeyError(name)


def _inward(name: str, pts, interior, **kw) -> Wall:
    """A wall through ``pts`` whose active side faces the point ``interior``."""
    pts = [tuple(float(c) for c in p) for p in pts]
    w = Wall(name, tuple(pts), **kw)
    if np.dot(w.normal, np.asarray(interior) - np.asarray(pts[0])) < 0:
        w = Wall(name, tuple(reversed(pts)), **kw)
    return w


def _square_frustum_walls(prefix: str, half_lo: float, z_lo: float, half_hi: float, z_hi: float, interior):
    """Four walls of a square frustum (or prism when half_lo == half_hi) between z_lo and z_hi."""
    a, b = half_lo, half_hi
    sides = {
        "x_lo": [(-a, -a, z_lo), (-a, a, z_lo), (-b, b, z_hi), (-b, -b, z_hi)],
        "x_hi": [(a, -a, z_lo), (a, a, z_lo), (b, b, z_hi), (b, -b, z_hi)],
        "y_lo": [(-a, -a, z_lo), (a, -a, z_lo), (b, -b, z_hi), (-b, -b, z_hi)],
        "y_hi": [(-a, a, z_lo), (a, a, z_lo), (b, b, z_hi), (-b, b, z_hi)],
    }
    return [_inward(f"{prefix}{k}", v, interior) for k, v in sides.items()]


def _outlet(half: float, open_time: float) -> Wall:
    return _inward("outlet", [(-half, -half, 0), (half, -half, 0), (half, half, 0), (-half, half, 0)],
                   (0, 0, 1), off_time=open_time)


def pyramidal_hopper(d: float, outlet_d: float = 8.0, angle_deg: float = 20.0, height_d: float = 75.0,
                     open_time: float = math.inf) -> Container:
    """Square pyramidal hopper: walls ``angle_deg`` from vertical, outlet ``outlet_d`` x ``outlet_d``."""
    if not 0 < angle_deg < 80:
        raise InputError(f"hopper_angle_deg: {angle_deg} out of range; allowed: > 0 and < 80")
    a = 0.5 * outlet_d * d
    H = height_d * d
    t = math.tan(math.radians(angle_deg))
    b = a + H * t
    walls = _square_frustum_walls("hopper_", a, 0.0, b, H, (0, 0, 0.5 * H)) + [_outlet(a, open_time)]
    return Container("hopper", walls, "outlet", ["outlet"], [w.name for w in walls[:4]], [], H, 2 * a, 2 * b,
                     hopper_height=H, half_width_at=lambda z: a + max(z, 0.0) * t,
                     info={"angle_rad": math.radians(angle_deg)})


def silo_with_hopper(d: float, width_d: float = 30.0, height_d: float = 72.0, angle_deg: float = 35.0,
                     outlet_d: float = 8.0, open_time: float = math.inf) -> Container:
    """Square silo with a pyramidal hopper bottom (``angle_deg`` from vertical); total height ``height_d``."""
    a, b = 0.5 * outlet_d * d, 0.5 * width_d * d
    if b <= a:
        raise InputError(f"width_d: {width_d} must exceed outlet_d ({outlet_d})")
    t = math.tan(math.radians(angle_deg))
    hh = (b - a) / t
    H = height_d * d
    if H <= hh:
        raise InputError(f"height_d: {height_d} must exceed the hopper height {hh / d:.1f} d")
    hopper = _square_frustum_walls("hopper_", a, 0.0, b, hh, (0, 0, 0.5 * hh))
    vertical = _square_frustum_walls("wall_", b, hh, b, H, (0, 0, 0.5 * (hh + H)))
    walls = hopper + vertical + [_outlet(a, open_time)]
    return Container("silo_hopper", walls, "outlet", ["outlet"], [w.name for w in hopper], [w.name for w in vertical],
                     H, 2 * a, 2 * b, hopper_height=hh,
                     half_width_at=lambda z: min(b, a + max(z, 0.0) * t), info={"angle_rad": math.radians(angle_deg)})


def flat_silo(d: float, width_d: float = 27.0, height_d: float = 85.0, outlet_d: float = 8.0,
              open_time: float = math.inf) -> Container:
    """Flat-bottomed square silo with a central square outlet: the bottom is a mitred frame
    of four coplanar trapezoids around the outlet (one plane for the contact search)."""
    a, b = 0.5 * outlet_d * d, 0.5 * width_d * d
    if b <= a:
        raise InputError(f"width_d: {width_d} must exceed outlet_d ({outlet_d})")
    H = height_d * d
    up = (0, 0, 1)
    frame = [
        _inward("bottom_x_lo", [(-b, -b, 0), (-a, -a, 0), (-a, a, 0), (-b, b, 0)], up),
        _inward("bottom_x_hi", [(b, -b, 0), (a, -a, 0), (a, a, 0), (b, b, 0)], up),
        _inward("bottom_y_lo", [(-b, -b, 0), (b, -b, 0), (a, -a, 0), (-a, -a, 0)], up),
        _inward("bottom_y_hi", [(-b, b, 0), (b, b, 0), (a, a, 0), (-a, a, 0)], up),
    ]
    vertical = _square_frustum_walls("wall_", b, 0.0, b, H, (0, 0, 0.5 * H))
    walls = vertical + frame + [_outlet(a, open_time)]
    return Container("flat_silo", walls, "outlet", [w.name for w in frame] + ["outlet"], [],
                     [w.name for w in vertical], H, 2 * a, 2 * b, half_width_at=lambda z: b)


def strip_area(wall: Wall, z_lo: float, z_hi: float, n: int = 64) -> float:
    """Area of the part of a planar wall between heights z_lo and z_hi (trapezoid strips on
    inclined walls), by clipping the polygon to the slab."""
    poly = np.asarray(wall.vertices, float)
    for z0, keep_above in ((z_lo, True), (z_hi, False)):
        out = []
        m = len(poly)
        for k in range(m):
            p, q = poly[k], poly[(k + 1) % m]
            pin = p[2] >= z0 if keep_above else p[2] <= z0
            qin = q[2] >= z0 if keep_above else q[2] <= z0
            if pin:
                out.append(p)
            if pin != qin:
                s = (z0 - p[2]) / (q[2] - p[2])
                out.append(p + s * (q - p))
        poly = np.asarray(out)
        if len(poly) < 3:
            return 0.0
    area = np.zeros(3)
    for k in range(1, len(poly) - 1):
        area += np.cross(poly[k] - poly[0], poly[k + 1] - poly[0])
    return 0.5 * float(np.linalg.norm(area))
