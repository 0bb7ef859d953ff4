#!/usr/bin/env bash
# Runs every test: the Rust unit and integration tests (physics, server over real sockets,
# Rerun logging), the check that static/ matches web/, the browser end-to-end tests against the
# real server in headless Chromium, and the read-back of recordings with the Rerun Python SDK.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --workspace --features hddas/rerun
bash scripts/check-web.sh
cargo build -p hddas --features rerun
node --test tests/e2e/
python3 -m unittest discover -s tests/rerun -p 'test_*.py' -v
