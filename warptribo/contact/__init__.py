"""Contact mechanics: statistical rough-contact theories (Greenwood–Williamson,
Persson) and the viscoelastic sliding-contact solver (Warp)."""
