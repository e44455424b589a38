"""Warp start-up and device handling shared by the Warp topics (DEM, sliding contact)."""

from __future__ import annotations

import os

from .errors import InputError

_initialised = False


def warp():
    """Import and initialise Warp once, quietly, with the kernel cache from
    ``WARP_CACHE_PATH`` when set (CI points it at a persistent folder)."""
    global _initialised
    import warp as wp

    if not _initialised:
        import logging

        # quiet start-up (Warp >= 1.10 uses log levels; older versions a `quiet` flag)
        if hasattr(wp.config, "log_level"):
            wp.config.log_level = logging.WARNING
        else:  # pragma: no cover
            wp.config.quiet = True
        wp.config.enable_backward = False   # no adjoints needed: halves compile time
        if os.environ.get("WARP_CACHE_PATH"):
            wp.config.kernel_cache_dir = os.environ["WARP_CACHE_PATH"]
        wp.init()
        _initialised = True
    return wp


def resolve_device(device: str):
    """A Warp device for ``cpu``, ``cuda`` or ``cuda:N``, or an InputError saying what exists."""
    wp = warp()
    names = [str(d) for d in wp.get_devices()]
    if device == "cuda":
        device = "cuda:0"
    if device not in names:
        raise InputError(f"device: {device!r} is not available here; allowed: {', '.join(names)}")
    return wp.get_device(device)
