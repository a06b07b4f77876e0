"""What the environment sets: the one place the package reads its environment variables.

* ``VIBROCONTACT_BOOK_BUILD``: set while the static HTML book is built (widgets render as
  snapshots, sweeps show no progress bar).

* ``VIBROCONTACT_SICONOS_PYTHON``: an interpreter that can ``import siconos`` (default
  ``/usr/bin/python3``, Debian's ``python3-siconos``); it runs :data:`SICONOS_PEER`.
* ``VIBROCONTACT_CHROMIUM``: the Chromium the browser tests drive (default
  ``/usr/bin/chromium``, Debian's ``chromium``).
"""
from __future__ import annotations

import os
from pathlib import Path

#: The Siconos peer script, shipped inside the package (an installed copy finds it too).
SICONOS_PEER = Path(__file__).resolve().with_name("siconos_peer.py")


def siconos_python() -> str:
    """``$VIBROCONTACT_SICONOS_PYTHON`` or ``/usr/bin/python3``."""
    return os.environ.get("VIBROCONTACT_SICONOS_PYTHON") or "/usr/bin/python3"


def chromium() -> str:
    """``$VIBROCONTACT_CHROMIUM`` or ``/usr/bin/chromium``."""
    return os.environ.get("VIBROCONTACT_CHROMIUM") or "/usr/bin/chromium"


BOOK_BUILD_ENV = "VIBROCONTACT_BOOK_BUILD"


def building_book() -> bool:
    """True when rendering for the static HTML book (``VIBROCONTACT_BOOK_BUILD``).

    Any value other than empty, ``0``, ``false``, ``no`` or ``off`` counts as set.
    """
    value = os.environ.get(BOOK_BUILD_ENV, "").strip().lower()
    return value not in ("", "0", "false", "no", "off")
