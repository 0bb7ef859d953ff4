#!/usr/bin/env bash
# Installs what the test suite needs on a fresh machine (Debian, run as root); scripts/test.sh
# runs it first, and on a machine that has everything it does nothing (each step checks first):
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
# node_modules is current when npm's own record of it (node_modules/.package-lock.json, written
# by `npm ci`) lists the same packages as package-lock.json.
if ! node -e '
  const fs = require("fs");
  const want = JSON.parse(fs.readFileSync("package-lock.json")).packages;
  const have = JSON.parse(fs.readFileSync("node_modules/.package-lock.json")).packages;
  for (const [k, v] of Object.entries(want)) if (k && !v.optional && have[k]?.version !== v.version) process.exit(1);
' 2>/dev/null; then
  npm ci --no-audit --no-fund
fi

if [[ "$(python3 -c 'import importlib.metadata as m; print(m.version("rerun-sdk"))' 2>/dev/null)" != "0.36.3" ]]; then
  python3 -m pip install --quiet --disable-pip-version-check "rerun-sdk==0.36.3"
fi
# pandas reads the CLI's CSV in a real pipe (server/tests/cli_pipe.rs) and the page's exported
# CSVs (tests/e2e/exports-units.test.mjs), as a user would.
if ! python3 -c 'import pandas' 2>/dev/null; then
  python3 -m pip install --quiet --disable-pip-version-check "pandas>=2"
fi
