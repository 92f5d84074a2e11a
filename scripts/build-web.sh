#!/usr/bin/env bash
# Build the web front end and put it where `fosssim serve` (and the browser tests) find it,
# without reinstalling the package: `npm run build` in web/, then web/dist copied to
# src/fosssim/server/static/. Builds are serialized by a lock, so two shells building at
# once never mix their outputs.
# Usage: bash scripts/build-web.sh
set -euo pipefail
cd "$(dirname "$0")/.."
exec 9>"${TMPDIR:-/tmp}/fosssim-web-build.lock"
flock 9
(cd web && { [[ -d node_modules ]] || npm ci --no-audit --no-fund; } && npm run build --silent)
rm -rf src/fosssim/server/static.new
cp -r web/dist src/fosssim/server/static.new
rm -rf src/fosssim/server/static
mv src/fosssim/server/static.new src/fosssim/server/static
echo "scripts/build-web.sh: built into src/fosssim/server/static/"
