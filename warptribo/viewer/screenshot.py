"""Headless screenshots of the viewer (docs image, browser tests): Chromium through Playwright.

    python -m warptribo.viewer.screenshot RESULTS_DIR out.png [--frame K] [--forces] [--cut]

Uses the Debian ``chromium`` (``/usr/bin/chromium``; never ``playwright install``) with a
fresh, empty profile. Software WebGL is enough for a few thousand spheres.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def chromium_path() -> str | None:
    for p in ("/usr/bin/chromium", "/usr/bin/chromium-browser"):
        if Path(p).exists():
            return p
    return shutil.which("chromium")


def launch(pw, viewport=(1400, 900)):
    """A persistent context on a new empty user-data-dir; returns (context, page)."""
    exe = chromium_path()
    if exe is None:
        raise RuntimeError("chromium not found (apt-get install chromium)")
    ctx = pw.chromium.launch_persistent_context(tempfile.mkdtemp(prefix="wt-chromium-"), executable_path=exe,
                                                args=CHROMIUM_ARGS, headless=True,
                                                viewport={"width": viewport[0], "height": viewport[1]})
    return ctx, (ctx.pages[0] if ctx.pages else ctx.new_page())


def colored_pixels(png: bytes, background=(255, 255, 255)) -> tuple[int, int]:
    """(pixels that differ from the background, pixels with colour: max - min channel > 40)."""
    import io

    import matplotlib.image as mpimg

    img = mpimg.imread(io.BytesIO(png), format="png")[..., :3]
    img = (img * 255).astype(np.int16) if img.dtype != np.uint8 else img.astype(np.int16)
    diff = np.abs(img - np.array(background, np.int16)).max(axis=-1) > 30
    chroma = (img.max(axis=-1) - img.min(axis=-1)) > 40
    return int(diff.sum()), int(chroma.sum())


_BIGGEST_CANVAS = """() => {
  let best = null, area = 0;
  for (const c of document.querySelectorAll('canvas')) {
    const r = c.getBoundingClientRect();
    if (r.width * r.height > area) { area = r.width * r.height; best = r; }
  }
  return best ? {x: best.x, y: best.y, width: best.width, height: best.height} : null;
}"""


def scene_shot(page) -> bytes:
    """PNG of the 3-D scene: the largest canvas on the page, minus the control panel on its right
    (viser overlays the panel on the canvas) and the top strip where notifications appear."""
    box = page.evaluate(_BIGGEST_CANVAS)
    if not box:
        return page.screenshot()
    clip = {"x": box["x"], "y": box["y"] + 160, "width": max(box["width"] - 380, 10),
            "height": max(box["height"] - 160, 10)}
    return page.screenshot(clip=clip)


def wait_drawn(page, min_colored: int = 200, timeout_s: float = 30.0) -> tuple[int, int]:
    """Wait until the 3-D canvas shows coloured pixels (the spheres); returns the last counts."""
    page.wait_for_selector("canvas", timeout=timeout_s * 1000)
    t0 = time.time()
    counts = (0, 0)
    while time.time() - t0 < timeout_s:
        counts = colored_pixels(scene_shot(page))
        if counts[1] >= min_colored:
            break
        time.sleep(0.5)
    return counts


def dismiss_notifications(page) -> None:
    """Hide toasts such as viser's "software WebGL rendering detected" (headless has no GPU)."""
    page.add_style_tag(content="[class*='Notification']{display:none !important}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results")
    ap.add_argument("out")
    ap.add_argument("--frame", type=int, default=-1, help="frame to show (default: the last)")
    ap.add_argument("--forces", action="store_true", help="show force lines")
    ap.add_argument("--cut", action="store_true", help="cut away the front half (y < 0)")
    ap.add_argument("--sphere-size", type=float, default=1.0, help="sphere radius scale (0.1-1)")
    ap.add_argument("--color", default="speed")
    ap.add_argument("--camera", default="iso")
    ap.add_argument("--size", default="1400x900")
    a = ap.parse_args(argv)
    from playwright.sync_api import sync_playwright

    from .app import serve

    server, app, url = serve(a.results, port=0)
    k = a.frame if a.frame >= 0 else app.src.n_frames - 1
    app.g_color.value = a.color
    app.g_pp.value = a.forces
    app.g_pw.value = a.forces
    app.g_size.value = a.sphere_size
    if a.cut:
        app.g_cut.value = "half: hide y < c"
    app.show(k)
    w, h = (int(x) for x in a.size.split("x"))
    with sync_playwright() as pw:
        ctx, page = launch(pw, (w, h))
        page.goto(url)
        wait_drawn(page)
        app.camera(a.camera)
        time.sleep(2.0)
        dismiss_notifications(page)
        time.sleep(0.5)
        page.screenshot(path=a.out)
        ctx.close()
    app.close()
    server.stop()
    print(f"wrote {a.out} (frame {k}, t = {app.src.time(k):.3f} s)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
