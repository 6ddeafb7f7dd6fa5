"""How swarmplan starts headless Chromium to render meshcat pages (tests, docs screenshots).

Debian's ``/usr/bin/chromium`` through Playwright's Python package (``scripts/install_browser.sh``
installs both; never ``playwright install``). WebGL runs on SwiftShader, and the background
networking that this machine's closed network would refuse is turned off.
"""

CHROMIUM = "/usr/bin/chromium"
"""Debian's Chromium binary."""

CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--use-gl=swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]
"""Launch flags: headless, software WebGL, no background traffic."""
