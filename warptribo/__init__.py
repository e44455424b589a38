"""warptribo: numerical tribology of (visco)elastic bodies.

Topics: DEM of hoppers and silos (``warptribo.dem``), viscoelastic friction of
asperities (``warptribo.contact``), mixed EHL of seals (``warptribo.lubrication``),
and the shared modules ``materials``, ``fitting`` and ``surfaces``.
SI units inside the library; units appear in names only at the edges.
"""

__version__ = "0.1.0"
