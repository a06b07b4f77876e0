"""When the studies show progress bars: the one place that reads the book-build switch for it.

The scenes take a plain ``progress`` flag (default off) and never look at the environment;
a study turns the reader's ``progress=None`` into a flag with :func:`show`.
"""
from __future__ import annotations

from .._paths import building_book


def show(progress: bool | None) -> bool:
    """``progress`` itself, or for ``None`` a bar except in the static book build (a tqdm bar
    there is a widget with no kernel behind it: an empty box)."""
    if progress is not None:
        return bool(progress)
    return not building_book()
