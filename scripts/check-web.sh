#!/usr/bin/env bash
# Checks the front end: the vendored uPlot in static/vendor/ is the one package-lock.json pins,
# every module of web/ parses, the JSDoc types hold (tsc --noEmit, see tsconfig.json), and the
# page's pure modules pass their unit tests.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

if [[ ! -x node_modules/.bin/tsc || ! -f node_modules/uplot/dist/uPlot.esm.js ]]; then
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund
fi

locked="$(node -p "require('./package-lock.json').packages['node_modules/uplot'].version")"
installed="$(node -p "require('./node_modules/uplot/package.json').version")"
if [[ "$locked" != "$installed" ]]; then
  echo "check-web: node_modules has uPlot $installed, package-lock.json pins $locked; run 'npm ci'" >&2
  exit 1
fi
status=0
for pair in uPlot.esm.js:dist/uPlot.esm.js uPlot.min.css:dist/uPlot.min.css \
  uPlot.esm.d.ts:dist/uPlot.d.ts uPlot.LICENSE:LICENSE; do
  vendored="static/vendor/${pair%%:*}"
  upstream="node_modules/uplot/${pair#*:}"
  if ! cmp -s "$vendored" "$upstream"; then
    echo "check-web: $vendored is not uPlot $locked's $upstream; run 'bash scripts/vendor-web.sh'" >&2
    status=1
  fi
done
[[ $status -eq 0 ]] || exit 1
echo "check-web: static/vendor/ holds uPlot $locked as locked"

# Nothing of ours in static/: it holds only third-party files served as they are.
ours="$(git ls-files --others --cached --exclude-standard -- static/ | grep -v '^static/vendor/' || true)"
if [[ -n "$ours" ]]; then
  echo "check-web: static/ holds files outside static/vendor/ (the page's source is web/):" >&2
  echo "$ours" >&2
  exit 1
fi

for f in web/js/*.js web/js/studies/*.js web/tests/*.mjs tests/e2e/*.mjs; do node --check "$f"; done
echo "check-web: every module in web/js, web/tests and tests/e2e parses"
node_modules/.bin/tsc --noEmit -p tsconfig.json
echo "check-web: tsc --noEmit found no type error"
node --test web/tests/
