"""Binary impacts run through the full DEM engine (used by the `impact` scene and the tests).

All impacts of a sweep live in one simulation, far enough apart not to meet:
particle pairs moving head-on at +-v/2, and single spheres hitting a flat wall at
x = 0 head-on or at an angle. Gravity is off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .contact_law import ContactLaw, sphere_inertia, sphere_mass
from .simulation import DemConfig, Particles, Simulation
from .walls import quad


@dataclass
class ImpactSet:
    """Impact cases; angles are measured from the wall normal (0 = head-on)."""
    pp_speeds: list          # m/s, relative approach speed of particle pairs
    pw_speeds: list          # m/s, normal impacts on the wall
    oblique_speed: float = 1.0
    oblique_angles_deg: tuple = ()


def run_impacts(cases: ImpactSet, radius: float, density: float, law: ContactLaw, dt: float,
                device: str = "cpu", gap: float = 1e-7, max_steps: int = 200000) -> dict:
    d = 2.0 * radius
    pitch = 6.0 * d
    x, v = [], []
    n_pp = len(cases.pp_speeds)
    for k, s in enumerate(cases.pp_speeds):                 # pairs far from the wall
        y = k * pitch
        x += [[40 * d, y, 0.0], [40 * d + d + gap, y, 0.0]]
        v += [[0.5 * s, 0.0, 0.0], [-0.5 * s, 0.0, 0.0]]
    pw = list(cases.pw_speeds)
    ob = [(cases.oblique_speed, a) for a in cases.oblique_angles_deg]
    wall_cases = [(s, 0.0) for s in pw] + ob
    for k, (s, ang) in enumerate(wall_cases):
        y = k * pitch
        a = math.radians(ang)
        x.append([radius + gap, y, 0.0])
        v.append([-s * math.cos(a), s * math.sin(a), 0.0])
    y_hi = max(len(wall_cases), 1) * pitch
    wall = quad("wall", (0, -pitch, -pitch), (0, y_hi, -pitch), (0, y_hi, pitch), (0, -pitch, pitch))
    vmax = max([1e-3] + [abs(s) for s in cases.pp_speeds] + [abs(s) for s, _ in wall_cases])
    cfg = DemConfig(dt=dt, gravity=[0.0, 0.0, 0.0], impact_speed_max=vmax, use_graph=False,
                    max_overlap_ratio=0.5)
    sim = Simulation(Particles(x=np.array(x), radius=radius, density=density, v=np.array(v)),
                     [wall], law, cfg, device)
    ipair = np.arange(n_pp) * 2
    iwall = np.arange(len(wall_cases)) + 2 * n_pp
    times, ov_pp, ov_w = [], [], []
    steps, touched_all, quiet = 0, False, 0
    while steps < max_steps:
        sim.run(1)
        steps += 1
        pos = sim.positions()
        o_pp = d - np.linalg.norm(pos[ipair + 1] - pos[ipair], axis=1)
        o_w = radius - pos[iwall, 0]
        times.append(steps * dt)
        ov_pp.append(o_pp)
        ov_w.append(o_w)
        touched_all = touched_all or bool(np.all(np.max(np.vstack(ov_pp), axis=0) > 0)) and \
            bool(np.all(np.max(np.vstack(ov_w), axis=0) > 0))
        if touched_all and np.all(o_pp < 0) and np.all(o_w < 0):
            quiet += 1
            if quiet > 3:
                break
    t = np.asarray(times)
    ov_pp, ov_w = np.vstack(ov_pp), np.vstack(ov_w)
    vel, spin = sim.velocities(), sim.angular_velocities()
    m = sphere_mass(radius, density)
    inertia = sphere_inertia(m, radius)
    out = {"steps": steps, "dt": dt, "t_n_min": sim.t_n}
    if n_pp:
        rel = vel[ipair, 0] - vel[ipair + 1, 0]
        out["pp_e_n"] = -rel / np.asarray(cases.pp_speeds)
        out["pp_contact_time"] = np.array([_contact_time(t, ov_pp[:, k]) for k in range(n_pp)])
        out["pp_momentum"] = m * (vel[ipair] + vel[ipair + 1])
        out["pp_spin"] = spin[ipair]
    nw = len(pw)
    if nw:
        out["pw_e_n"] = vel[iwall[:nw], 0] / np.asarray(pw)
        out["pw_contact_time"] = np.array([_contact_time(t, ov_w[:, k]) for k in range(nw)])
    if ob:
        idx = iwall[nw:]
        vin = np.array([[-s * math.cos(math.radians(a)), s * math.sin(math.radians(a))] for s, a in ob])
        jn = m * (vel[idx, 0] - vin[:, 0])           # normal impulse from the wall (+x)
        jt = m * (vel[idx, 1] - vin[:, 1])           # tangential impulse (negative: opposes +y)
        out["ob_angle_deg"] = np.array(cases.oblique_angles_deg, dtype=float)
        out["ob_e_n"] = vel[idx, 0] / -vin[:, 0]
        out["ob_impulse_ratio"] = -jt / (law.mu_pw * jn)
        out["ob_spin"] = spin[idx, 2]
        out["ob_spin_sliding_theory"] = law.mu_pw * jn * radius / inertia   # omega = mu J_n R / I
        # contact-point tangential velocity after the impact (y-velocity + spin contribution)
        out["ob_vt_contact_after"] = vel[idx, 1] - spin[idx, 2] * radius   # v + w x (-R e_x)
        out["ob_rebound_angle_deg"] = np.degrees(np.arctan2(vel[idx, 1], vel[idx, 0]))
    return out


def _contact_time(t: np.ndarray, overlap: np.ndarray) -> float:
    """Duration of the first contact, with linear interpolation of the overlap sign changes."""
    pos = np.nonzero(overlap > 0)[0]
    if pos.size == 0:
        return float("nan")
    a = pos[0]
    b = a
    while b + 1 < len(overlap) and overlap[b + 1] > 0:
        b += 1
    t0 = t[a] if a == 0 else t[a - 1] + (t[a] - t[a - 1]) * (-overlap[a - 1]) / (overlap[a] - overlap[a - 1])
    t1 = t[b] if b + 1 >= len(t) else t[b] + (t[b + 1] - t[b]) * overlap[b] / (overlap[b] - overlap[b + 1])
    return float(t1 - t0)


def sliding_threshold_tan(mu: float, e_n: float, mass: float, radius: float, inertia: float) -> float:
    """tan(angle from normal) above which a sphere slides on a wall through the whole impact:
    v_t / v_n >= mu (1 + e_n) (1 + m R^2 / I)."""
    return mu * (1.0 + e_n) * (1.0 + mass * radius ** 2 / inertia)
