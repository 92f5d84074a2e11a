#!/usr/bin/env bash
# Set up everything the test suite needs on a fresh machine, then run it.
# Usage: bash scripts/test.sh [pytest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install -q -e '.[test]'
# The course's reference trajectories live beside the project when they are available.
if [[ -z "${FOSSSIM_ORACLE_DIR:-}" && -d ../shared/oracle ]]; then
  export FOSSSIM_ORACLE_DIR="$(cd ../shared/oracle && pwd)"
fi
exec python3 -m pytest "$@"
