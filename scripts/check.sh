#!/usr/bin/env bash
# The inner loop for an edit (README "Test it"), about two minutes on a warm tree: formatting,
# clippy with every warning denied, the Rust unit and integration tests without the Rerun
# feature (the heavy SDK stays out of this loop; scripts/test.sh builds it), the page's types
# (tsc) and its unit tests. It needs only what scripts/setup.sh installs for the page's checks
# (node_modules), which check-web.sh installs itself when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n== check: %s\n' "$1"; }

step "cargo fmt --check"
cargo fmt --all --check
step "clippy, warnings denied"
cargo clippy --workspace --all-targets --locked -- -D warnings
step "Rust tests (without the Rerun feature)"
cargo test --workspace --locked
step "the page: vendored uPlot, parse, tsc, unit tests"
bash scripts/check-web.sh
printf '\ncheck: all passed\n'
