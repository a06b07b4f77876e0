#!/usr/bin/env bash
# Build the book as static HTML in _build/html, executing every notebook.
# Creates .venv/ and installs the pinned packages first if needed (which also warms
# numba's cache: tools/setup-venv.sh runs python -m vibrocontact.warmup).
#   usage: tools/build-book.sh
# Warnings are errors (-W), references are checked (-n).
# The notebooks run afresh at every build, in parallel on the machine's cores
# (VIBROCONTACT_BOOK_JOBS=N to choose), into an empty jupyter-cache folder that the
# Sphinx build then reads (myst-nb's "cache" mode); _config.yml itself keeps
# execute_notebooks: force, so a plain `jupyter-book build .` also runs everything.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

start=$SECONDS
tools/setup-venv.sh "${VIBROCONTACT_EXTRAS:-book}"
setup_time=$((SECONDS - start))

# Display helpers (vibrocontact.display) render static snapshots, not widgets.
export VIBROCONTACT_BOOK_BUILD=1
# Kernels must use matplotlib's inline backend: with MPLBACKEND=Agg inherited,
# plt.show() would output nothing and figures (and their labels) would vanish.
unset MPLBACKEND
# A fresh build every time: stale pages of removed chapters must not survive, and no
# executed notebook of an earlier build may be read back.
rm -rf _build/html _build/jupyter_execute _build/.doctrees _build/.jupyter_cache
mkdir -p _build
start=$SECONDS
echo "== executing the notebooks"
.venv/bin/python tools/execute_book.py _build/.jupyter_cache
execute_time=$((SECONDS - start))

# _config.yml with the execution switched to reading that cache.
.venv/bin/python - <<'PY'
import yaml
config = yaml.safe_load(open("_config.yml"))
config.setdefault("execute", {}).update(execute_notebooks="cache", cache="_build/.jupyter_cache")
with open("_build/config-built.yml", "w") as out:
    out.write("# written by tools/build-book.sh from _config.yml: do not edit\n")
    yaml.safe_dump(config, out, sort_keys=False)
PY
start=$SECONDS
echo "== building the book"
.venv/bin/jupyter-book build -W -n --keep-going --all --config _build/config-built.yml .
echo "== set-up ${setup_time} s, notebooks ${execute_time} s, Sphinx $((SECONDS - start)) s"
echo "== the book is at $root/_build/html/index.html"
