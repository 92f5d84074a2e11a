#!/usr/bin/env bash
# Set up everything the test suite needs on a fresh machine, then run it:
# the system packages (Node.js/npm to build the web front end, Chromium for the
# browser tests, bubblewrap and libseccomp for the sandbox of users' code, CHOLMOD
# and OpenBLAS for the implicit integrators' sparse Cholesky), the Python package
# with its test extra (which builds the front end), then the front end's unit tests
# (Vitest) and the Python tests (pytest,
# the browser tests included).
# Usage: bash scripts/test.sh [pytest arguments]   (with arguments, only pytest runs)
# PYTHON=path/to/python picks the interpreter to install into (default: python3).
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"

missing=()
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)
[[ -x /usr/bin/chromium ]] || missing+=(chromium)
# bubblewrap isolates the workers that run users' code (the sandbox tests need it), and
# libseccomp is what the seccomp filter loads.
command -v bwrap >/dev/null 2>&1 || missing+=(bubblewrap)
ldconfig -p 2>/dev/null | grep -q libseccomp.so.2 || missing+=(libseccomp2)
# CHOLMOD's headers and library, which scikit-sparse (the implicit integrators' sparse
# Cholesky) builds against.
[[ -f /usr/include/suitesparse/cholmod.h ]] || missing+=(libsuitesparse-dev)
# An optimized BLAS for CHOLMOD: its supernodal factorization spends its time in BLAS, and
# Debian's default reference BLAS makes the implicit integrators' solve about 3x slower. The
# serial build: threads of its own would busy-wait against the simulator's on shared cores.
blas="$(ldconfig -p 2>/dev/null | awk '/libblas\.so\.3 /{print $NF; exit}')"
[[ -n "$blas" && "$(readlink -f "$blas")" == *openblas* ]] || missing+=(libopenblas0-serial)
if ((${#missing[@]})); then
  if [[ "$(id -u)" -ne 0 ]]; then
    echo "scripts/test.sh: please install these Debian packages first: ${missing[*]}" >&2
    exit 1
  fi
  echo "scripts/test.sh: installing ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi

"$PY" -m pip install -q -e '.[test]'
# Fill the compiled kernels' disk cache once, before the tests: otherwise the first test
# process of each kind compiles them (about a minute, cold) while browser tests run beside it.
"$PY" -c "from fosssim import kernels; kernels.warm()"

# The course's reference trajectories live beside the project when they are available.
if [[ -z "${FOSSSIM_ORACLE_DIR:-}" && -d ../shared/oracle ]]; then
  export FOSSSIM_ORACLE_DIR="$(cd ../shared/oracle && pwd)"
fi

# Both runners always run; the script fails if either failed.
web_status=0
if (($# == 0)); then
  # The front end's unit tests (npm ci already ran in the install above).
  (cd web && npm test) || web_status=$?
fi
py_status=0
"$PY" -m pytest "$@" || py_status=$?
if ((web_status != 0)); then
  echo "scripts/test.sh: the front end's tests (npm test) failed with status $web_status" >&2
fi
if ((py_status != 0)); then exit "$py_status"; fi
exit "$web_status"
