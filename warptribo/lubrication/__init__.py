"""Mixed (elasto)hydrodynamic lubrication of seals: flow factors, Reynolds equation with
mass-conserving cavitation, elastic influence coefficients and the seal model."""
