#!/usr/bin/env bash
# Print the path of a supported Python (3.11, 3.12 or 3.13) found on this machine.
#   usage: tools/find-python.sh [preferred|oldest|newest|all]   (default: preferred)
# preferred: python3.11 on the PATH, else python3.12, python3.13, python3 (if 3.11-3.13).
# oldest/newest/all look further: the PATH, /usr/bin, /usr/local/bin and pyenv's versions.
# Exits 1 with a message if none is found.
set -euo pipefail
mode="${1:-preferred}"

version_of() {  # prints "3.11.2" for a working supported interpreter, nothing otherwise
    "$1" -c 'import sys; v = sys.version_info
if (3, 11) <= v[:2] <= (3, 13): print("%d.%d.%d" % v[:3])' 2>/dev/null || true
}

candidates=()
for name in python3.11 python3.12 python3.13 python3; do
    path="$(command -v "$name" 2>/dev/null || true)"
    [[ -n "$path" ]] && candidates+=("$path")
done
if [[ "$mode" != preferred ]]; then
    for path in /usr/bin/python3.1[123] /usr/local/bin/python3.1[123] \
                "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.1[123]*/bin/python3; do
        [[ -x "$path" ]] && candidates+=("$path")
    done
fi

found=()  # "version path" lines
for path in "${candidates[@]}"; do
    v="$(version_of "$path")"
    [[ -n "$v" ]] && found+=("$v $path")
done
if (( ${#found[@]} == 0 )); then
    echo "error: no Python 3.11, 3.12 or 3.13 found (set PYTHON=/path/to/python3.11)" >&2
    exit 1
fi
case "$mode" in
    preferred) echo "${found[0]#* }" ;;
    oldest) printf '%s\n' "${found[@]}" | sort -V | head -n 1 | cut -d' ' -f2- ;;
    newest) printf '%s\n' "${found[@]}" | sort -V | tail -n 1 | cut -d' ' -f2- ;;
    all) printf '%s\n' "${found[@]}" | sort -V -u ;;
    *) echo "usage: $0 [preferred|oldest|newest|all]" >&2; exit 2 ;;
esac
