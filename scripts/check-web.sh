#!/usr/bin/env bash
# Fails when the committed static/ is not what scripts/build-web.sh makes from web/ and the
# locked uPlot, so the served page never drifts from its source.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

if [[ ! -f node_modules/uplot/dist/uPlot.esm.js ]]; then
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund
fi
bash scripts/build-web.sh
for f in web/js/*.js; do node --check "$f"; done
# The page's pure modules (frame decoding, share links, drag throttle) have unit tests.
node --test web/tests/

# Tracked files that changed, and files in static/ that are not tracked at all.
changed="$(git status --porcelain --untracked-files=all -- static/)"
if [[ -n "$changed" ]]; then
  echo "check-web: static/ differs from what scripts/build-web.sh makes from web/:" >&2
  echo "$changed" >&2
  echo "run 'bash scripts/build-web.sh' and commit static/" >&2
  exit 1
fi
echo "check-web: static/ is up to date"
