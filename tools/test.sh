#!/usr/bin/env bash
# Everything CI checks: set up .venv, build the book (-W), run the unit tests,
# run every notebook with nbval, and check the built pages in headless Chromium.
#   usage: tools/test.sh
# Every stage runs even if an earlier one failed; the exit status is non-zero
# if any failed. Stage durations are printed at the end.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

declare -a summary=()
failed=0
stage() {  # stage NAME COMMAND...: run, time and record one stage
    local name="$1"; shift
    local start=$SECONDS status
    echo
    echo "======== $name"
    "$@"
    status=$?
    summary+=("$(printf '%-28s %5ss  %s' "$name" "$((SECONDS - start))" \
        "$([[ $status == 0 ]] && echo ok || echo "FAILED ($status)")")")
    [[ $status == 0 ]] || failed=1
    return 0
}

install_chromium() {
    [[ -x /usr/bin/chromium ]] && { echo "/usr/bin/chromium present"; return 0; }
    if [[ $(id -u) == 0 ]] && command -v apt-get >/dev/null; then
        apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y chromium
    else
        echo "warning: /usr/bin/chromium missing and cannot apt-get install it" >&2
    fi
    return 0
}

nbval_book() {
    local notebooks
    mapfile -t notebooks < <(find book -name '*.ipynb' -not -path '*/.ipynb_checkpoints/*' | sort)
    if (( ${#notebooks[@]} == 0 )); then echo "no notebooks in book/"; return 0; fi
    .venv/bin/python -m pytest -q -p no:cacheprovider --durations=5 --nbval-lax --nbval-current-env \
        "${notebooks[@]}"
}

stage "setup .venv"        tools/setup-venv.sh test
if [[ ! -x .venv/bin/python ]]; then echo "error: no .venv, stopping" >&2; exit 1; fi
stage "chromium"           install_chromium
stage "build book (-W -n)" env VIBROCONTACT_EXTRAS=test tools/build-book.sh
stage "pytest tests"       .venv/bin/python -m pytest -q --durations=5 tests --ignore=tests/browser
stage "nbval book/"        nbval_book
if [[ -x /usr/bin/chromium ]]; then
    # Chromium is there, so a browser test that cannot run is a failure, not a skip.
    export VIBROCONTACT_REQUIRE_BROWSER=1
fi
stage "browser tests"      .venv/bin/python -m pytest -q tests/browser

echo
echo "======== summary (total ${SECONDS}s)"
printf '%s\n' "${summary[@]}"
exit "$failed"
