"""Large-strain visco-hyperelastic finite elements on warp.fem: the thesis' FE model of
hysteresis friction (thesis Chapter 4.3 and Appendix A.3).

A rubber block (plane strain, or axisymmetric) meshed with structured quadrilaterals graded
towards its top, Total-Lagrangian kinematics, a mixed displacement–pressure element that
does not lock for nu -> 1/2, a Mooney–Rivlin / neo-Hookean glassy law scaled by any Prony
series (finite-strain viscoelasticity with internal variables per Maxwell arm and
quadrature point, advanced with the exact exponential recurrence), and a rigid analytic
surface (sum of sines, cylinder, flat) pressed into the top and slid over it, with an
active-set contact whose gaps are exact and an optional regularised Coulomb interface
friction. Quasi-static: Newton with line search per step, inertia neglected. See
docs/fem.md for the model, the verification and the limits. (``oring.py`` in this folder is
the separate O-ring model of the seal scenes.)

Modules (one concept each):

* :mod:`.mesh` — :class:`BlockSpec` (geometry, mesh, element, boundary conditions),
  :func:`block_mesh` (graded ``Quadmesh2D`` input);
* :mod:`.material` — :class:`HyperelasticLaw`, :class:`ViscoHyperelastic` (``from_prony``,
  ``elastic``);
* :mod:`.fem_kernels` — the warp.fem integrands and Warp kernels (float64);
* :mod:`.discretisation` — spaces, quadrature, fields, warp.fem assembly;
* :mod:`.element_assembly` — condensed element tangents (a Warp kernel; the CPU path);
* :mod:`.linsolve` — scipy SuperLU (CPU) and warp.optim Krylov (device) solvers;
* :mod:`.layered_lu` — block-tridiagonal LU over the mesh layers (CuPy on CUDA: the GPU's
  direct solver);
* :mod:`.warp_linear` — the Newton direction with warp.sparse on the device;
* :mod:`.rigid` — :class:`SineSurface`, :class:`CylinderSurface`, :class:`FlatSurface`;
* :mod:`.contact` — :class:`ContactOptions`, the node-to-rigid active-set contact;
* :mod:`.solver` — :class:`BlockModel` (boundary conditions, ``step``), :class:`SolverOptions`;
* :mod:`.sliding` — :class:`FESliding` (press, slide, ``run_to_steady``, snapshots); the speed
  history :class:`Motion` is the core :mod:`warptribo.motion` (shared with the half-space marcher);
* :mod:`.reference` — closed forms used by the tests.

Example (the thesis' Table 4.1 cell, surface A)::

    from warptribo.fem import BlockSpec, FESliding, Motion, SineSurface, ViscoHyperelastic
    mat = ViscoHyperelastic.from_prony(prony_model)            # C10, C01 from E0, C01/C10 = 1/4
    block = BlockSpec(width=100e-6, height=500e-6, nx=100, ny=30, grading=40.0, periodic=True)
    fe = FESliding(block, mat, SineSurface([(4e-6, 100e-6)]), pressure=1e6)
    run = fe.run_to_steady(Motion(speed=10e-3), steps_per_period=40)
    run.mean["mu"], run.mean["contact_fraction"], run.mean["penetration"], run.mean["dissipation"]
"""

from .contact import ContactOptions
from ..motion import Motion
from .material import HyperelasticLaw, ViscoHyperelastic
from .mesh import BlockMesh, BlockSpec, block_mesh, graded_coordinates
from .rigid import CylinderSurface, FlatSurface, RigidSurface, SineSurface
from .sliding import FESliding, SlidingRun, SlidingStep, period_mean
from .solver import BlockModel, SolverOptions, StepInfo

__all__ = [
    "BlockSpec", "BlockMesh", "block_mesh", "graded_coordinates",
    "HyperelasticLaw", "ViscoHyperelastic",
    "RigidSurface", "SineSurface", "CylinderSurface", "FlatSurface",
    "ContactOptions", "Motion",
    "BlockModel", "SolverOptions", "StepInfo",
    "FESliding", "SlidingRun", "SlidingStep", "period_mean",
]
