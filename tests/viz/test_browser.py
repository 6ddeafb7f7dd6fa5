"""meshcat in a real browser: headless Chromium (Debian's) through Playwright renders the viewer.

Three ways in: the self-contained page `swarmplan view --html` writes (file://), the live
server of a `Viewer` (WebSocket), and `swarmplan view` serving until it is stopped. Each test
waits until the page's meshcat viewer holds the scene and its animation, scrubs to a fixed
time, screenshots the page and counts pixels of the robot's orange and the obstacles'
blue-grey by hue and chroma (lighting changes brightness, not hue). WebGL runs on SwiftShader.

Needs ``/usr/bin/chromium`` and the ``playwright`` package (``scripts/install_browser.sh``);
without them the tests are skipped with a reason saying so (``SWARMPLAN_REQUIRE_BROWSER=1``
turns the skip into a failure; ``SWARMPLAN_CHROMIUM`` names another Chromium binary).
Screenshots go to ``$TMPDIR/swarmplan-browser/`` (their paths are printed; ``SWARMPLAN_SHOTS``
names another folder), never into the checkout.
"""

from __future__ import annotations

import colorsys
import os
import selectors
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from swarmplan.viz.browser import CHROMIUM as DEBIAN_CHROMIUM
from swarmplan.viz.browser import CHROMIUM_ARGS
from swarmplan.viz.colors import OBSTACLE_RGB, ROBOT_RGB, TARGET_RGB
from tests.viz.fixture_plan import write_fixture_plan

pytestmark = pytest.mark.browser

SHOTS = Path(os.environ.get("SWARMPLAN_SHOTS") or Path(tempfile.gettempdir()) / "swarmplan-browser")
CHROMIUM = os.environ.get("SWARMPLAN_CHROMIUM", DEBIAN_CHROMIUM)
REQUIRE = os.environ.get("SWARMPLAN_REQUIRE_BROWSER") == "1"  # fail instead of skipping
VIEWPORT = {"width": 1000, "height": 700}
WAIT_MS = 30_000
FULL_TOUR = {"order": tuple(range(15)), "closed": True, "colliding": ()}
MIN_PIXELS = 400  # the arm covers several thousand pixels at this size, each cylinder more

SCENE_READY = """(expected) => {
    if (typeof viewer === 'undefined' || !viewer.animator) return false;
    let meshes = 0;
    viewer.scene.traverse(o => { if (o.isMesh) meshes += 1; });
    return meshes >= expected && viewer.animator.actions.length > 0;
}"""
SCRUB = """(t) => {
    viewer.animator.pause();
    viewer.animator.seek(t);
    viewer.set_dirty();
    return new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done)));
}"""


# -- colour counting --------------------------------------------------------------------------
def hue_chroma(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hue [deg] and chroma (max − min, in [0, 1]) of an (h, w, 3) uint8 RGB image."""
    rgb = image[..., :3].astype(float) / 255.0
    top, bottom = rgb.max(axis=-1), rgb.min(axis=-1)
    chroma = top - bottom
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    safe = np.where(chroma > 0, chroma, 1.0)
    hue = np.select(
        [top == r, top == g],
        [((g - b) / safe) % 6.0, (b - r) / safe + 2.0],
        (r - g) / safe + 4.0,
    )
    return 60.0 * hue, chroma


def count_colour(
    image: np.ndarray, rgb: tuple[float, ...], hue_tol: float = 12.0, min_chroma: float = 0.15
) -> int:
    """Pixels whose hue is within ``hue_tol`` degrees of ``rgb``'s and whose chroma is visible."""
    target_hue = 360.0 * colorsys.rgb_to_hsv(*rgb[:3])[0]
    hue, chroma = hue_chroma(image)
    distance = np.abs((hue - target_hue + 180.0) % 360.0 - 180.0)
    return int(np.count_nonzero((distance <= hue_tol) & (chroma >= min_chroma)))


def test_colour_counter_on_synthetic_pixels():
    dark_orange = (np.array(ROBOT_RGB) * 0.5 * 255).astype(np.uint8)  # shaded: same hue
    image = np.zeros((2, 3, 3), dtype=np.uint8)
    image[0, 0] = (255, 140, 0)
    image[0, 1] = dark_orange
    image[0, 2] = (200, 200, 200)  # grey: no chroma
    image[1, 0] = (np.array(OBSTACLE_RGB) * 255).astype(np.uint8)
    image[1, 1] = (0, 0, 255)  # pure blue: 240°, outside the obstacles' 216° ± 12°
    image[1, 2] = (220, 20, 20)  # the red tool tip is not orange
    assert count_colour(image, ROBOT_RGB) == 2
    assert count_colour(image, OBSTACLE_RGB) == 1


# -- the browser ------------------------------------------------------------------------------
def _not_run(reason: str) -> None:
    message = f"BROWSER TEST NOT RUN: {reason} (run scripts/install_browser.sh)"
    if REQUIRE:
        pytest.fail(message + "; SWARMPLAN_REQUIRE_BROWSER=1 forbids skipping")
    print(f"\n*** {message} ***", file=sys.stderr)
    pytest.skip(message)


@pytest.fixture(scope="module")
def browser():
    if not Path(CHROMIUM).exists():
        _not_run(f"{CHROMIUM} is missing")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _not_run("the playwright package is missing")
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(
            executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True, timeout=WAIT_MS
        )
        try:
            yield chromium
        finally:
            chromium.close()


@dataclass(frozen=True)
class Rendered:
    """Screenshots of one page at several animation times, and the animation's length."""

    pixels: dict[float, np.ndarray]
    duration_s: float


def render(browser, url: str, name: str, seeks_s: list[float], expected_meshes: int) -> Rendered:
    """Open ``url``, wait for the scene, and screenshot it scrubbed to each time in ``seeks_s``.

    A screenshot is retaken (for up to 20 s) until both colours show, since SwiftShader may
    need a few frames after the scene arrives. The first one is saved as ``SHOTS/NAME.png``.
    """
    from PIL import Image

    page = browser.new_page(viewport=VIEWPORT)
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    try:
        page.goto(url, wait_until="load", timeout=WAIT_MS)
        page.wait_for_function(SCENE_READY, arg=expected_meshes, timeout=WAIT_MS)
        duration = float(page.evaluate("() => viewer.animator.duration"))
        SHOTS.mkdir(parents=True, exist_ok=True)
        shots = {}
        for k, seek_s in enumerate(seeks_s):
            shot = SHOTS / (f"{name}.png" if k == 0 else f"{name}_{k}.png")
            deadline = time.monotonic() + 20
            while True:
                page.evaluate(SCRUB, seek_s)
                page.screenshot(path=str(shot))
                pixels = np.asarray(Image.open(shot).convert("RGB"))
                found = count_colour(pixels, ROBOT_RGB), count_colour(pixels, OBSTACLE_RGB)
                if min(found) >= MIN_PIXELS or time.monotonic() > deadline:
                    break
                time.sleep(0.5)
            print(
                f"\nscreenshot at t = {seek_s:.2f} s: {shot} (orange {found[0]} px, "
                f"blue-grey {found[1]} px)"
            )
            shots[seek_s] = pixels
        assert not errors, f"page errors: {errors}"
        return Rendered(shots, duration)
    finally:
        page.close()


def orange_mask(pixels: np.ndarray) -> np.ndarray:
    hue, chroma = hue_chroma(pixels)
    target = 360.0 * colorsys.rgb_to_hsv(*ROBOT_RGB)[0]
    return (np.abs((hue - target + 180.0) % 360.0 - 180.0) <= 12.0) & (chroma >= 0.15)


def assert_scene_colours(pixels: np.ndarray) -> None:
    orange = count_colour(pixels, ROBOT_RGB)
    blue_grey = count_colour(pixels, OBSTACLE_RGB)
    green = count_colour(pixels, TARGET_RGB)
    absent = count_colour(pixels, (0.0, 1.0, 1.0))  # nothing cyan is drawn in a plan replay
    assert orange >= MIN_PIXELS, f"robot orange: {orange} px"
    assert blue_grey >= MIN_PIXELS, f"obstacle blue-grey: {blue_grey} px"
    assert green >= 30, f"target green: {green} px"
    assert absent < 50, f"cyan (never drawn): {absent} px"


def expected_meshes(scene) -> int:
    """Meshes the page must hold: robot visuals, obstacles, target spheres."""
    return len(scene.robot.visual_model.geometryObjects) + len(scene.obstacles) + len(scene.targets)


def url_answers(url: str) -> bool:
    try:
        with urllib.request.urlopen(url, timeout=2) as response:
            return response.status == 200
    except (urllib.error.URLError, ConnectionError, TimeoutError):
        return False


# -- tests ------------------------------------------------------------------------------------
@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_static_html_page_shows_robot_and_obstacles(browser, tmp_path, paper_scene):
    from swarmplan.cli import main
    from swarmplan.viz import load_plan_replay

    plan = write_fixture_plan(tmp_path, plan_options=FULL_TOUR)
    page = tmp_path / "paper.html"
    assert main(["view", str(plan), "--html", str(page), "--fps", "30"]) == 0
    replay = load_plan_replay(plan)
    waypoints, ends = replay.waypoints()
    at_target_8, at_start = float(ends[8]) / 30.0, 0.0
    shown = render(
        browser,
        page.resolve().as_uri(),
        "paper_static",
        [at_target_8, at_start],
        expected_meshes(paper_scene),
    )
    # The whole motion is in the page: 177 keyframes at 30 fps.
    assert shown.duration_s == pytest.approx((len(waypoints) - 1) / 30.0, abs=1e-3)
    assert_scene_colours(shown.pixels[at_target_8])
    assert_scene_colours(shown.pixels[at_start])
    # Scrubbing moves the arm: the orange pixels at the two times mostly differ.
    a, b = orange_mask(shown.pixels[at_target_8]), orange_mask(shown.pixels[at_start])
    overlap = np.count_nonzero(a & b) / min(np.count_nonzero(a), np.count_nonzero(b))
    assert overlap < 0.5, f"the arm barely moved between t = 0 and t = {at_target_8:.2f} s"


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_live_server_page_shows_robot_and_obstacles(browser, tmp_path, paper_scene):
    from swarmplan.viz import Viewer, load_plan_replay, show_plan

    replay = load_plan_replay(write_fixture_plan(tmp_path, plan_options=FULL_TOUR))
    with Viewer.start() as viewer:
        show_plan(viewer, replay, fps=30.0)
        shown = render(browser, viewer.url, "paper_live", [2.0], expected_meshes(paper_scene))
    assert viewer.server.poll() is not None
    assert_scene_colours(shown.pixels[2.0])


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_view_command_serves_until_terminated(browser, tmp_path, paper_scene):
    plan = write_fixture_plan(tmp_path)
    command = [sys.executable, "-m", "swarmplan.cli", "view", str(plan)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    url = None
    try:
        with selectors.DefaultSelector() as selector:
            selector.register(process.stdout, selectors.EVENT_READ)
            deadline = time.monotonic() + 30
            while url is None and time.monotonic() < deadline and process.poll() is None:
                if selector.select(timeout=1.0):
                    line = process.stdout.readline()
                    if line.startswith("meshcat: "):
                        url = line.split(" ", 1)[1].strip()
        assert url, f"no URL printed; stderr: {process.stderr.read() if process.poll() else ''}"
        shown = render(browser, url, "paper_cli", [0.5], expected_meshes(paper_scene))
        assert_scene_colours(shown.pixels[0.5])
    finally:
        process.terminate()
        try:
            rc = process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=5)
            raise
        finally:
            process.stdout.close()
            process.stderr.close()
    assert rc == 0
    assert not url_answers(url), "the server outlived `swarmplan view`"
