"""numba's cache of the package's kernels, kept in step with their sources.

numba keys a cached function on its own file's time stamp and size only. A kernel whose callee
lives in another file (``contact_lcp.solve_contact``, called by ``_kernel.run`` and by
Moreau-Jean's loop) keeps running the callee's old code from the cache after the callee is
edited, with no sign. So at import the package hashes the sources of its compiled modules (those
that import numba's ``njit``) and, when the digest differs from the one written beside the cache,
removes numba's cache files (``*.nbi``, ``*.nbc``) from the package's own ``__pycache__``
folders: the kernels then compile again. A fresh install has no cache and only writes the
digest. Nothing is done where ``NUMBA_CACHE_DIR`` puts the cache elsewhere (that folder is the
user's) or where the package's folder cannot be written (an installed copy: its sources do not
change).
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
#: the file beside the cache that holds the digest of the sources it was filled from
DIGEST_FILE = "vibrocontact-kernels.sha256"
MARKER = b"from numba import " + b"njit"  # split: this module is no kernel


def _kernel_texts(package: Path):
    """``(path, bytes)`` of the package's modules with compiled functions (they import numba's
    ``njit``), sorted by path; each file is read once."""
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if MARKER in text:
            yield path, text


def kernel_sources(package: Path = PACKAGE) -> list[Path]:
    """The package's modules with compiled functions, sorted."""
    return [path for path, _ in _kernel_texts(package)]


def sources_digest(package: Path = PACKAGE) -> str:
    """SHA-256 over the kernel modules' relative paths and contents."""
    digest = hashlib.sha256()
    for path, text in _kernel_texts(package):
        digest.update(path.relative_to(package).as_posix().encode() + b"\0")
        digest.update(text + b"\0")
    return digest.hexdigest()


def keep_in_step(package: Path = PACKAGE, environ=None) -> int:
    """Remove numba's cache files under ``package`` if its kernel sources changed since the
    cache was filled (the digest in ``__pycache__/`` :data:`DIGEST_FILE` differs), and write the
    new digest. Returns the number of files removed; never raises for a file it cannot read,
    remove or write (the cache is then as numba left it)."""
    environ = os.environ if environ is None else environ
    if environ.get("NUMBA_CACHE_DIR"):
        return 0
    try:
        digest = sources_digest(package)
    except OSError:
        return 0
    record = package / "__pycache__" / DIGEST_FILE
    try:
        if record.read_text(encoding="ascii").strip() == digest:
            return 0
    except (OSError, UnicodeDecodeError):
        pass
    if not os.access(package, os.W_OK):
        return 0
    removed = 0
    for folder in package.rglob("__pycache__"):
        for path in folder.iterdir():
            if path.suffix in (".nbi", ".nbc"):
                try:
                    path.unlink()
                    removed += 1
                except OSError:
                    pass
    try:
        record.parent.mkdir(exist_ok=True)
        partial = record.with_name(f"{DIGEST_FILE}.{os.getpid()}.tmp")
        partial.write_text(digest + "\n", encoding="ascii")
        os.replace(partial, record)  # atomic: a concurrent import reads the old or the new
    except OSError:
        pass
    return removed
