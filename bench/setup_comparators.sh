#!/usr/bin/env bash
# Optional comparators for bench/planner.py --comparators: pyperplan and Fast Downward (the
# up-fast-downward wheel carries its binaries), in their own venv under bench/out/, so that neither
# is a dependency of the project or of CI.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${1:-$ROOT/bench/out/comparators-venv}"
[ -x "$VENV/bin/python" ] || /usr/bin/python3 -m venv "$VENV"
"$VENV/bin/pip" install -q --disable-pip-version-check pyperplan==2.1 up-fast-downward==1.0.0
"$VENV/bin/python" -c "import glob, pyperplan; assert glob.glob(\"$VENV/lib/python3*/site-packages/up_fast_downward/downward/fast-downward.py\"); print(\"comparators ready in $VENV\")"
