"""Per-kernel GPU time of one DEM step on the dense bench packing (where the time goes).

    python bench/dem_profile.py --device cuda --sizes 40000 400000 --steps 200

Runs the step loop uncaptured under Warp's CUDA-event timing (wp.timing_begin), so the
per-kernel times exclude graph savings; the captured-graph step time is printed beside them.
Prints a table per size; never a pass/fail test.
"""

from __future__ import annotations

import argparse
import collections
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.dem import R, RHO, dense_bed  # noqa: E402
from warptribo.dem.contact_law import ContactLaw  # noqa: E402
from warptribo.dem.simulation import DemConfig, Particles, Simulation  # noqa: E402


def _us_per_step(x, walls, device: str, steps: int, **config) -> tuple[Simulation, float]:
    """A simulation of the bed, warmed up (compile, capture), and its wall time per step [us]."""
    sim = Simulation(Particles(x=x, radius=R, density=RHO), walls, ContactLaw(), DemConfig(dt=5e-7, **config), device)
    sim.run(201)
    sim.wp.synchronize_device(sim.device)
    t0 = time.perf_counter()
    sim.run(steps)
    sim.wp.synchronize_device(sim.device)
    return sim, (time.perf_counter() - t0) / steps * 1e6


def profile(n_target: int, device: str, steps: int, layout: str, forces: str) -> None:
    x, walls = dense_bed(n_target)
    sim, graph_us = _us_per_step(x, walls, device, steps, graph_chunk=100, layout=layout, forces=forces)
    plain, plain_us = _us_per_step(x, walls, device, steps, use_graph=False, layout=layout, forces=forces)
    wp = sim.wp
    wp.timing_begin(cuda_filter=wp.TIMING_ALL)
    plain.run(steps)
    results = wp.timing_end()
    agg = collections.defaultdict(lambda: [0, 0.0])
    for r in results:
        agg[r.name][0] += 1
        agg[r.name][1] += r.elapsed
    total = sum(v[1] for v in agg.values())
    print(f"\n## N = {sim.n}, layout {layout}, forces {forces}, {steps} steps, rebuilds in window: "
          f"{plain.rebuilds}; captured graph {graph_us:.1f} us/step, plain launches {plain_us:.1f} us/step, "
          f"sum of GPU activity {1e3 * total / steps:.1f} us/step")
    print("| activity | calls | us per step | share |")
    print("|---|---:|---:|---:|")
    for name, (c, ms) in sorted(agg.items(), key=lambda kv: -kv[1][1]):
        print(f"| {name} | {c} | {1e3 * ms / steps:.2f} | {ms / total:.1%} |")
    # a forced rebuild, timed alone
    wp.timing_begin(cuda_filter=wp.TIMING_ALL)
    plain._rebuild()
    res = wp.timing_end()
    print("rebuild: " + ", ".join(f"{r.name} {1e3 * r.elapsed:.1f} us" for r in res))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--sizes", type=int, nargs="+", default=[40000, 400000])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--variants", nargs="+", default=["slot:fused", "slot:fused_walls", "slot:split", "particle:split"],
                    help="LAYOUT:FORCES pairs")
    args = ap.parse_args()
    from warptribo.warp_util import warp
    warp()
    for n in args.sizes:
        for v in args.variants:
            layout, forces = v.split(":")
            profile(n, args.device, args.steps, layout, forces)


if __name__ == "__main__":
    main()
