#!/usr/bin/env bash
# Runs every test: the Rust unit and integration tests (physics, server over real sockets,
# Rerun logging), the check that static/ matches web/, the browser end-to-end tests against the
# real server in headless Chromium, and the read-back of recordings with the Rerun Python SDK.
set -euo pipefail
cd "$(dirname "$0")/.."

# This also builds target/debug/hddas (with the rerun feature) for the server's CLI tests; the
# browser and Rerun tests below use that same binary. A separate `cargo build -p hddas` would
# resolve features without the dev-dependencies and rebuild much of the Rerun SDK for nothing.
cargo fmt --all --check
cargo test --workspace --features hddas/rerun
bash scripts/check-web.sh
node --test tests/e2e/
python3 -m unittest discover -s tests/rerun -p 'test_*.py' -v
