#!/usr/bin/env bash
# Builds the served front end: copies web/ into static/ and vendors uPlot from node_modules.
# The page is plain ES modules, so this is a copy; static/ is committed so that a fresh clone
# serves the dashboard without running this.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

uplot="node_modules/uplot/dist"
if [[ ! -f "$uplot/uPlot.esm.js" ]]; then
  echo "build-web: $uplot is missing; run 'npm ci' first" >&2
  exit 1
fi

rm -rf static
mkdir -p static/js static/vendor
cp web/index.html web/style.css static/
cp web/js/*.js static/js/
cp "$uplot/uPlot.esm.js" static/vendor/uPlot.esm.js
cp "$uplot/uPlot.min.css" static/vendor/uPlot.min.css
cp node_modules/uplot/LICENSE static/vendor/uPlot.LICENSE
echo "build-web: static/ rebuilt from web/ and uPlot $(node -p "require('./node_modules/uplot/package.json').version")"
