#!/usr/bin/env bash
# The test command (README "Test it"): on a fresh machine it first installs what the tests need
# (scripts/setup.sh: Debian's Chromium, the npm dev dependencies, the Rerun Python SDK), then
# runs every test: formatting; the Rust unit and integration tests (physics, the golden runs,
# the server over real sockets, Rerun logging); the test build whose defaults differ from
# run-spec version 1 (old share links still reproduce); the release binary as `cargo install`
# makes it; the page's checks (vendored uPlot, types, unit tests); the browser suite in headless
# Chromium against the real server, HDDAS_E2E_ROUNDS times in a row (default 5: a flaky browser
# test is a defect, and one green round does not show it is not flaky); the read-back of
# recordings with the Rerun Python SDK.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh

cargo fmt --all --check
# The self-contained dashboard binary, without the Rerun SDK (what `cargo run --release` and
# `cargo install --path server` build); tests/e2e/installed-binary.test.mjs serves from a copy,
# and the load test (server/tests/load.rs) holds it to its bounds, as issue 20 measured them.
cargo build --release -p hddas
# This also builds target/debug/hddas (with the rerun feature) for the server's CLI tests; the
# browser and Rerun tests below use that same binary. A separate `cargo build -p hddas` would
# resolve features without the dev-dependencies and rebuild much of the Rerun SDK for nothing.
# `--include-ignored`: the load test (its bounds are the release server's) runs here only.
HDDAS_LOAD_SERVER="$PWD/target/release/hddas" cargo test --workspace --features hddas/rerun -- --include-ignored
bash scripts/check-web.sh
rounds="${HDDAS_E2E_ROUNDS:-5}"
for round in $(seq 1 "$rounds"); do
  echo "browser suite, round $round of $rounds"
  # A test that waits for something that never comes fails after 10 minutes, by name, instead
  # of holding the run until CI's limit.
  node --test --test-timeout=600000 tests/e2e/
done
python3 -m unittest discover -s tests/rerun -p 'test_*.py' -v
