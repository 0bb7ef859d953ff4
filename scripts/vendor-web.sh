#!/usr/bin/env bash
# Refreshes static/vendor/ from node_modules: uPlot's ES module, its stylesheet, its type
# declarations (used by tsc only) and its licence, at the version package-lock.json pins.
# Run it after changing the uplot version in package.json; commit static/vendor/.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

uplot="node_modules/uplot"
if [[ ! -f "$uplot/dist/uPlot.esm.js" ]]; then
  echo "vendor-web: $uplot is missing; run 'npm ci' first" >&2
  exit 1
fi
mkdir -p static/vendor
cp "$uplot/dist/uPlot.esm.js" static/vendor/uPlot.esm.js
cp "$uplot/dist/uPlot.min.css" static/vendor/uPlot.min.css
cp "$uplot/dist/uPlot.d.ts" static/vendor/uPlot.esm.d.ts
cp "$uplot/LICENSE" static/vendor/uPlot.LICENSE
echo "vendor-web: static/vendor/ holds uPlot $(node -p "require('./$uplot/package.json').version")"
