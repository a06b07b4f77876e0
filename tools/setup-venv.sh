#!/usr/bin/env bash
# Create .venv/ at the repository root (if missing) and install the package
# with the pinned versions of constraints.txt.
#   usage: tools/setup-venv.sh [book|test]      (default: test)
# PYTHON may name the interpreter (default: python3.11, else python3 if 3.11).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
extras="${1:-test}"
cd "$root"

if [[ ! -x .venv/bin/python ]]; then
    python="${PYTHON:-}"
    if [[ -z "$python" ]]; then
        if command -v python3.11 >/dev/null; then python=python3.11; else python=python3; fi
    fi
    if ! "$python" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
        echo "error: $python is not Python 3.11 (set PYTHON=/path/to/python3.11)" >&2
        exit 1
    fi
    echo "== creating .venv with $("$python" --version)"
    "$python" -m venv .venv
fi

# Skip pip when nothing it reads has changed since the last successful install.
stamp=".venv/.installed-$extras"
want="$(cat constraints.txt pyproject.toml | sha256sum | cut -d' ' -f1)"
if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
    echo "== .venv is up to date ($extras)"
    exit 0
fi
echo "== installing -e .[$extras] with constraints.txt"
.venv/bin/python -m pip install --quiet -c constraints.txt -e ".[$extras]"
echo "$want" > "$stamp"
