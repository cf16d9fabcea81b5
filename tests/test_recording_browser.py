"""A recording as a user sees it: rerun's own web viewer renders it in headless Chromium
(WebGL through SwiftShader, no GPU), with only loopback traffic.

Needs Debian's ``chromium`` (``apt-get install chromium``) and ``playwright`` from PyPI
(``pip install playwright``; it drives ``/usr/bin/chromium``, no browser download);
skipped, saying so, where either is missing. The screenshot is kept in
``$DEM_SCREENSHOTS`` (default: the test's temporary folder).
"""

from __future__ import annotations

import http.server
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from functools import partial
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [
    pytest.mark.browser,
    pytest.mark.slow,
    pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium: "
                       "apt-get install chromium"),
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Files(http.server.SimpleHTTPRequestHandler):
    """Serves the recording to the viewer page (another port: CORS allowed)."""

    def end_headers(self) -> None:
        self.send_header("Access-Control-Allow-Origin", "*")
        super().end_headers()

    def log_message(self, *args) -> None:  # quiet
        pass


def _wait_port(port: int, timeout: float) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise TimeoutError(f"nothing listens on 127.0.0.1:{port} after {timeout} s")


def _is_loopback(url: str) -> bool:
    return url.startswith(("http://127.0.0.1:", "ws://127.0.0.1:", "data:", "blob:"))


def _coloured(img: np.ndarray) -> np.ndarray:
    """Pixels of a clear colour (not the interface's whites, greys and black)."""
    return (img.max(axis=2) - img.min(axis=2)) > 0.3


def _looks_rendered(img: np.ndarray) -> tuple[int, int]:
    """Coloured pixels in the 3-D view (left of the middle, where the default blueprint
    puts the specimen) and in the plot column right of it (1400 x 900 window)."""
    h, w, _ = img.shape
    view = img[int(0.08 * h): int(0.55 * h), int(0.15 * w): int(0.52 * w)]
    plots = img[int(0.05 * h): int(0.62 * h), int(0.53 * w): int(0.78 * w)]
    return int(_coloured(view).sum()), int(_coloured(plots).sum())


def test_web_viewer_renders_the_specimen_and_the_plots(tmp_path):
    playwright = pytest.importorskip("playwright.sync_api",
                                     reason="needs playwright: pip install playwright")
    from matplotlib.image import imread

    from dem.lab import BondedMaterial, CompressionTest, StopCriteria
    from dem.packing import CollectiveRearrangement, CylinderMould

    # the main job's recording (dem compress: on events), on a 20 x 40 mm specimen
    specimen = CollectiveRearrangement(r_min=1.0e-3, r_max=2.0e-3).pack(
        CylinderMould(0.02, 0.04), seed=3)
    path = tmp_path / "compress.rrd"
    test = CompressionTest(specimen, BondedMaterial.reference(dt=2e-7, strain_rate=5.0),
                           sample_every=50, record=path)
    test.run(StopCriteria(post_peak=0.6, max_strain=0.006))
    files = http.server.ThreadingHTTPServer(("127.0.0.1", 0),
                                            partial(_Files, directory=str(tmp_path)))
    threading.Thread(target=files.serve_forever, daemon=True).start()
    web, grpc = _free_port(), _free_port()
    rerun = Path(sys.executable).with_name("rerun")
    # started without a file: the page fetches the recording from the file server
    viewer = subprocess.Popen([str(rerun), "--serve-web", "--bind", "127.0.0.1",
                               "--web-viewer-port", str(web), "--port", str(grpc)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)  # its own group: the wrapper's child too
    blocked: list[str] = []
    finished: list[str] = []
    shots = Path(os.environ.get("DEM_SCREENSHOTS", tmp_path))
    shots.mkdir(parents=True, exist_ok=True)
    shot = shots / "recording_in_browser.png"
    counts = (0, 0)
    try:
        _wait_port(web, 60)
        url = (f"http://127.0.0.1:{web}/?url=http://127.0.0.1:{files.server_port}/"
               f"{path.name}")
        with playwright.sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=[
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                "--ignore-gpu-blocklist"])
            page = browser.new_page(viewport={"width": 1400, "height": 900})

            def only_loopback(route):
                if _is_loopback(route.request.url):
                    route.continue_()
                else:  # fonts, examples: nothing leaves the machine
                    blocked.append(route.request.url)
                    route.abort()

            page.route("**/*", only_loopback)
            page.on("console", lambda m: finished.append(m.text)
                    if "has finished" in m.text else None)
            page.goto(url)
            end = time.monotonic() + float(os.environ.get("DEM_VIEWER_TIMEOUT_S", "240"))
            while time.monotonic() < end:  # software rendering: settles in 20-120 s
                time.sleep(5.0)
                page.screenshot(path=str(shot))
                counts = _looks_rendered(imread(shot)[:, :, :3])
                if finished and counts[0] > 2000 and counts[1] > 1000:
                    break
            browser.close()
    finally:
        # ``rerun`` is a wrapper that starts the viewer binary: end the whole group, or the
        # binary outlives the test
        try:
            os.killpg(viewer.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        viewer.wait(timeout=30)
        files.shutdown()
    assert finished, f"the viewer never finished loading the recording ({shot})"
    view, plots = counts
    assert view > 2000, f"the 3-D view shows no coloured specimen: {view} pixels ({shot})"
    assert plots > 1000, f"the plots hold no coloured lines: {plots} pixels ({shot})"
    assert not [u for u in blocked if _is_loopback(u)]
