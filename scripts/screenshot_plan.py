"""Screenshot a plan page (``swarmplan plan --html`` / ``swarmplan view --html``) in Chromium.

    python scripts/screenshot_plan.py PAGE.html OUT.png [--at SECONDS]

Uses Debian's Chromium through Playwright (``bash scripts/install_browser.sh``), waits until the
meshcat scene and its animation have arrived, scrubs the animation to ``--at`` seconds and
writes a 1000×700 PNG. For the docs; the real-browser test is ``tests/viz/test_browser.py``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

READY = """() => typeof viewer !== 'undefined' && viewer.animator
    && viewer.animator.actions.length > 0"""
SCRUB = """(t) => { viewer.animator.pause(); viewer.animator.seek(t); viewer.set_dirty();
    return new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done))); }"""


def main() -> None:
    """Render the page and write the PNG."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("page")
    parser.add_argument("out")
    parser.add_argument("--at", type=float, default=0.0, help="animation time [s]")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    from swarmplan.viz.browser import CHROMIUM, CHROMIUM_ARGS

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1000, "height": 700})
        page.goto(Path(args.page).resolve().as_uri(), wait_until="load", timeout=60_000)
        page.wait_for_function(READY, timeout=60_000)
        page.evaluate(SCRUB, args.at)
        page.wait_for_timeout(1500)
        page.evaluate(SCRUB, args.at)
        page.screenshot(path=args.out)
        browser.close()
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
