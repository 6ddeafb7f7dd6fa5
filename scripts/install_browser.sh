#!/usr/bin/env bash
# Install what the real-browser test (tests/viz/test_browser.py) needs:
#   - Debian's chromium (/usr/bin/chromium) through apt-get, and
#   - Playwright's Python package into the project's .venv (pip).
# It never runs `playwright install` (that downloads a browser build; we use Debian's).
#
# Idempotent: whatever is already there is left alone. Never fails: when something cannot be
# installed it says so on stderr and exits 0, and the browser test then skips with a reason.
#
# Usage: bash scripts/install_browser.sh            (as root, e.g. in .ci/run)
#        PYTHON=/path/to/python bash scripts/install_browser.sh
set -u

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PYTHON="${PYTHON:-$ROOT/.venv/bin/python}"
CHROMIUM=/usr/bin/chromium

say() { echo "install_browser: $*" >&2; }

install_chromium() {
    if [ -x "$CHROMIUM" ]; then
        say "chromium present ($("$CHROMIUM" --version 2>/dev/null | head -n 1))"
        return 0
    fi
    if ! command -v apt-get >/dev/null 2>&1; then
        say "WARNING: no apt-get here; cannot install chromium (the browser test will skip)"
        return 0
    fi
    local sudo=""
    if [ "$(id -u)" != 0 ]; then
        if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
            sudo="sudo -n"
        else
            say "WARNING: not root and no password-less sudo; cannot install chromium"
            return 0
        fi
    fi
    say "installing chromium with apt-get ..."
    export DEBIAN_FRONTEND=noninteractive
    if ! timeout 600 $sudo apt-get update -q >/tmp/install_browser_apt.log 2>&1; then
        say "WARNING: apt-get update failed (see /tmp/install_browser_apt.log); trying anyway"
    fi
    if timeout 1200 $sudo apt-get install -y -q --no-install-recommends \
        chromium fonts-dejavu-core fonts-liberation >>/tmp/install_browser_apt.log 2>&1 \
        && [ -x "$CHROMIUM" ]; then
        say "chromium installed ($("$CHROMIUM" --version 2>/dev/null | head -n 1))"
    else
        say "WARNING: could not install chromium (see /tmp/install_browser_apt.log);" \
            "the browser test will skip"
    fi
}

install_playwright() {
    if [ ! -x "$PYTHON" ]; then
        say "WARNING: no Python at $PYTHON; cannot install playwright"
        return 0
    fi
    if "$PYTHON" -c "import playwright.sync_api" >/dev/null 2>&1; then
        say "playwright present ($("$PYTHON" -m pip show playwright 2>/dev/null | grep '^Version' || true))"
        return 0
    fi
    say "installing playwright (Python package only; no browser download) ..."
    if timeout 600 "$PYTHON" -m pip install -q "playwright>=1.65" >/tmp/install_browser_pip.log 2>&1 \
        && "$PYTHON" -c "import playwright.sync_api" >/dev/null 2>&1; then
        say "playwright installed"
    else
        say "WARNING: could not install playwright (see /tmp/install_browser_pip.log);" \
            "the browser test will skip"
    fi
}

install_chromium
install_playwright
exit 0
