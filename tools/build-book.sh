#!/usr/bin/env bash
# Build the book as static HTML in _build/html, executing every notebook.
# Creates .venv/ and installs the pinned packages first if needed.
#   usage: tools/build-book.sh
# Warnings are errors (-W), references are checked (-n).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

tools/setup-venv.sh "${VIBROCONTACT_EXTRAS:-book}"

# Display helpers (vibrocontact.display) render static snapshots, not widgets.
export VIBROCONTACT_BOOK_BUILD=1
# Kernels must use matplotlib's inline backend: with MPLBACKEND=Agg inherited,
# plt.show() would output nothing and figures (and their labels) would vanish.
unset MPLBACKEND
# A fresh build every time: stale pages of removed chapters must not survive.
rm -rf _build/html _build/jupyter_execute _build/.doctrees
echo "== building the book"
.venv/bin/jupyter-book build -W -n --keep-going --all .
echo "== the book is at $root/_build/html/index.html"
