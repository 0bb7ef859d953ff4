#!/usr/bin/env bash
# Installs what the test suite needs on a fresh machine (Debian, run as root):
# Debian's Chromium for the browser tests, the npm dev dependencies (playwright-core drives that
# Chromium; it never downloads a browser of its own), and the Rerun Python SDK that reads
# recordings back. Rust itself comes with the machine.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v chromium >/dev/null 2>&1; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium
fi

export PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1
npm ci --no-audit --no-fund

python3 -m pip install --quiet --disable-pip-version-check "rerun-sdk==0.36.3"
