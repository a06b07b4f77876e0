#!/usr/bin/env bash
# Everything CI checks: set up .venv, build the book (-W -n), run the unit tests (on the
# oldest and on the newest Python 3.11-3.13 of the machine), the slow property profile,
# every notebook with nbval, and the built pages and live widgets in headless Chromium.
#   usage: tools/test.sh
# Every stage runs even if an earlier one failed; the exit status is non-zero if any
# failed. A stage that cannot run (no Chromium, no JupyterLab, no playwright) fails
# with a message: it is never passed with its tests skipped. Stage durations are
# printed at the end.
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
    summary+=("$(printf '%-34s %5ss  %s' "$name" "$((SECONDS - start))" \
        "$([[ $status == 0 ]] && echo ok || echo "FAILED ($status)")")")
    [[ $status == 0 ]] || failed=1
    return 0
}

# The external programs, from the one place their overrides are read (vibrocontact._paths).
path_of() { .venv/bin/python -c "from vibrocontact import _paths; print(_paths.$1())"; }

setup_main_venv() {  # a fresh clone gets .venv on the oldest supported Python of the machine
    if [[ ! -x .venv/bin/python && -z "${PYTHON:-}" ]]; then
        PYTHON="$(tools/find-python.sh oldest)" || return 1
        export PYTHON
    fi
    tools/setup-venv.sh test
}

install_system_packages() {  # Debian's chromium and python3-siconos, when root and missing
    local chromium siconos_python want=()
    chromium="$(path_of chromium)"
    siconos_python="$(path_of siconos_python)"
    [[ -x "$chromium" ]] || want+=(chromium)
    "$siconos_python" -c 'import siconos.kernel' 2>/dev/null || want+=(python3-siconos)
    if (( ${#want[@]} == 0 )); then
        echo "$chromium and Siconos (under $siconos_python) are present"
        return 0
    fi
    if [[ $(id -u) == 0 ]] && command -v apt-get >/dev/null; then
        echo "installing ${want[*]} with apt-get"
        apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y "${want[@]}"
    else
        echo "cannot install ${want[*]}: not root or no apt-get (the checks below say what fails)"
    fi
    return 0
}

browser_prerequisites() {  # the browser stage must be able to run at all
    local chromium missing=0
    chromium="$(path_of chromium)"
    if [[ ! -x "$chromium" ]]; then
        echo "error: no Chromium at $chromium: the browser tests cannot run." \
             "Install Debian's chromium (apt-get install chromium) or set VIBROCONTACT_CHROMIUM." >&2
        missing=1
    fi
    if ! .venv/bin/python -c 'import playwright.sync_api' 2>/dev/null; then
        echo "error: python playwright is not importable in .venv: the browser tests cannot run" \
             "(tools/setup-venv.sh test installs it)." >&2
        missing=1
    fi
    if ! .venv/bin/jupyter-lab --version >/dev/null 2>&1; then
        echo "error: JupyterLab does not run from .venv: the live-widget test cannot run" \
             "(tools/setup-venv.sh test installs it)." >&2
        missing=1
    fi
    (( missing == 0 )) && echo "Chromium ($chromium), playwright and JupyterLab are there"
    return "$missing"
}

pytest_some() {  # pytest_some WHAT ARGS...: pytest, where collecting nothing is a failure
    local what="$1"; shift
    "$@"
    local status=$?
    if [[ $status == 5 ]]; then
        echo "error: pytest collected no $what (exit 5): nothing was tested" >&2
    fi
    return "$status"
}

slow_tests() {  # the tests marked slow, with the larger example budget of the slow profile
    VIBROCONTACT_HYPOTHESIS_PROFILE=slow pytest_some "slow tests" .venv/bin/python -m pytest -q \
        --durations=5 -m slow tests --ignore=tests/browser
}

nbval_book() {
    local notebooks
    mapfile -t notebooks < <(find book -name '*.ipynb' -not -path '*/.ipynb_checkpoints/*' | sort)
    if (( ${#notebooks[@]} == 0 )); then echo "error: no notebooks in book/" >&2; return 1; fi
    .venv/bin/python -m pytest -q -p no:cacheprovider --durations=5 --nbval-lax --nbval-current-env \
        "${notebooks[@]}"
}

newest_python_unit_tests() {  # the unit tests again on the newest Python 3.11-3.13 found
    local newest main_minor new_minor venv
    newest="$(tools/find-python.sh newest)" || return 1
    main_minor="$(.venv/bin/python -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
    new_minor="$("$newest" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
    if [[ "$new_minor" == "$main_minor" ]]; then
        echo "the newest Python found ($newest) is a $main_minor, like .venv's:" \
             "the unit tests above ran on it (Pythons found: $(tools/find-python.sh all | cut -d' ' -f1 | sort -u | tr '\n' ' '))"
        return 0
    fi
    venv=".venv-$new_minor"
    VENV="$venv" PYTHON="$newest" tools/setup-venv.sh test || return 1
    pytest_some "unit tests" "$venv/bin/python" -m pytest -q -p no:cacheprovider --durations=5 \
        -m "not slow" tests --ignore=tests/browser
}

# The browser tests fail (never skip) when Chromium, playwright or the built site is missing.
export VIBROCONTACT_REQUIRE_BROWSER=1

stage "setup .venv"                  setup_main_venv
if [[ ! -x .venv/bin/python ]]; then echo "error: no .venv, stopping" >&2; exit 1; fi
stage "chromium, python3-siconos"    install_system_packages
stage "browser prerequisites"        browser_prerequisites
stage "build book (-W -n)"           env VIBROCONTACT_EXTRAS=test tools/build-book.sh
stage "pytest tests ($(.venv/bin/python -c 'import platform; print(platform.python_version())'))" \
    pytest_some "unit tests" .venv/bin/python -m pytest -q --durations=5 -m "not slow" tests \
    --ignore=tests/browser
stage "pytest -m slow (slow profile)" slow_tests
stage "pytest tests (newest Python)"  newest_python_unit_tests
stage "nbval book/"                  nbval_book
stage "browser tests"                pytest_some "browser tests" .venv/bin/python -m pytest -q \
    tests/browser

echo
echo "======== summary (total ${SECONDS}s)"
printf '%s\n' "${summary[@]}"
exit "$failed"
