#!/usr/bin/env bash
# Create a virtual environment (if missing) and install the package into it with
# the pinned versions of constraints.txt.
#   usage: tools/setup-venv.sh [book|test]      (default: test)
# PYTHON names the interpreter (any Python 3.11-3.13; default: python3.11 on the
# PATH, else python3.12, python3.13; see tools/find-python.sh).
# VENV names the folder (default .venv, at the repository root).
# Then it compiles the package's numba kernels once (python -m vibrocontact.warmup), so
# that notebooks and tests start warm; a failed warm-up is an error.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
extras="${1:-test}"
venv="${VENV:-.venv}"
cd "$root"

if [[ ! -x "$venv/bin/python" ]]; then
    python="${PYTHON:-$(tools/find-python.sh preferred)}"
    if ! "$python" -c 'import sys; sys.exit(not (3, 11) <= sys.version_info[:2] <= (3, 13))'; then
        echo "error: $python is not Python 3.11, 3.12 or 3.13 (set PYTHON=/path/to/python3.11)" >&2
        exit 1
    fi
    echo "== creating $venv with $("$python" --version) ($python)"
    "$python" -m venv "$venv"
fi

# Skip pip when nothing it reads has changed since the last successful install.
stamp="$venv/.installed-$extras"
want="$(cat constraints.txt pyproject.toml | sha256sum | cut -d' ' -f1)"
start=$SECONDS
if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
    echo "== $venv is up to date ($extras, $("$venv/bin/python" --version))"
else
    echo "== installing -e .[$extras] with constraints.txt into $venv ($("$venv/bin/python" --version))"
    "$venv/bin/python" -m pip install --quiet -c constraints.txt -e ".[$extras]"
    echo "$want" > "$stamp"
    echo "== installed in $((SECONDS - start)) s"
fi

# Compile every numba kernel once (a few seconds when numba's cache is already warm), so
# that no notebook or test waits for the compiler. A failure stops the set-up.
if ! "$venv/bin/python" -m vibrocontact.warmup; then
    echo "error: the numba warm-up failed (python -m vibrocontact.warmup, output above)" >&2
    exit 1
fi
