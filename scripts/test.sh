#!/usr/bin/env bash
# The test command (README "Test it"), what CI runs: every test once, on a fresh machine too.
# It first installs what the tests need (scripts/setup.sh, which does nothing when all is
# there), then: formatting and clippy (warnings denied); the release binary as `cargo install`
# makes it; the Rust unit and integration tests with the Rerun feature (physics, the golden
# runs of every run-spec version, the server over real sockets, the CLI, Rerun logging) and the
# load test against the release binary; the page's checks (vendored uPlot, types, unit tests);
# the browser suite in headless Chromium against the real server, HDDAS_E2E_ROUNDS times in a
# row (default 2: a flaky browser test still shows; 5 for the flake hunt before a release);
# the read-back of recordings with the Rerun Python SDK. It ends with where the time went.
# scripts/check.sh is the inner loop for an edit.
set -euo pipefail
cd "$(dirname "$0")/.."

timings=()
step() {
  local name="$1" start=$SECONDS
  shift
  printf '\n== test: %s\n' "$name"
  "$@"
  timings+=("$(printf '%6ds  %s' $((SECONDS - start)) "$name")")
}
report() {
  printf '\n== where the time went (wall, %d s in all)\n' "$SECONDS"
  printf '%s\n' "${timings[@]}"
}
trap report EXIT

browser_suite() {
  local rounds="${HDDAS_E2E_ROUNDS:-2}" round
  for round in $(seq 1 "$rounds"); do
    echo "browser suite, round $round of $rounds"
    # A test that waits for something that never comes fails after 10 minutes, by name,
    # instead of holding the run until CI's limit.
    node --test --test-timeout=600000 tests/e2e/
  done
}

step "set-up (scripts/setup.sh)" bash scripts/setup.sh
step "cargo fmt --check" cargo fmt --all --check
# Without the Rerun feature: the SDK's 260 crates would be checked a second time for clippy.
step "clippy, warnings denied" cargo clippy --workspace --all-targets --locked -- -D warnings
# The self-contained dashboard binary, without the Rerun SDK (what `cargo run --release` and
# `cargo install --path server` build): tests/e2e/installed-binary.test.mjs serves from a copy,
# and the load test (server/tests/load.rs) holds it to its bounds.
step "release build" cargo build --release -p hddas --locked
# This also builds target/debug/hddas with the Rerun feature, which the CLI tests, the browser
# suite and the Rerun read-back below all use. `--include-ignored`: the load test, whose bounds
# are the release server's, runs here only.
step "Rust tests (with the Rerun feature) and the load test" \
  env HDDAS_LOAD_SERVER="$PWD/target/release/hddas" \
  cargo test --workspace --features hddas/rerun --locked -- --include-ignored
step "the page's checks" bash scripts/check-web.sh
step "browser suite" browser_suite
step "Rerun read-back (Python SDK)" python3 -m unittest discover -s tests/rerun -p 'test_*.py' -v
