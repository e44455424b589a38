"""Discrete element method (Warp): viscoelastic spheres in containers with polygon walls."""
