"""numba's cache is removed when the kernels' sources change (numba itself keys a cached
function on its own file only, so an edited callee in another file ran stale)."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from vibrocontact import _numba_cache as NC


def fake_package(root: Path) -> Path:
    """A package with two kernel modules (one in a subfolder), a plain module, and numba cache
    files beside them (and a .pyc, which is not numba's)."""
    pkg = root / "pkg"
    (pkg / "methods" / "__pycache__").mkdir(parents=True)
    (pkg / "__pycache__").mkdir()
    (pkg / "kernel.py").write_text("from numba import njit\n@njit\ndef f(x):\n    return x\n")
    (pkg / "methods" / "loop.py").write_text("from numba import njit\n")
    (pkg / "plain.py").write_text("X = 1\n")
    for name in ("__pycache__/kernel.f-3.py311.nbi", "__pycache__/kernel.f-3.py311.1.nbc",
                 "methods/__pycache__/loop.g-1.py311.nbi", "__pycache__/plain.cpython-311.pyc"):
        (pkg / name).write_bytes(b"x")
    return pkg


def cache_files(pkg: Path) -> set[str]:
    return {p.name for p in pkg.rglob("*") if p.suffix in (".nbi", ".nbc")}


def test_the_kernel_modules_are_those_that_import_njit():
    names = {p.name for p in NC.kernel_sources()}
    assert {"_kernel.py", "contact_lcp.py", "linalg.py", "loop_parts.py", "energy.py",
            "moreau_jean.py", "penalty.py", "contact_laws.py"} <= names
    assert "_numba_cache.py" not in names and "integrate.py" not in names


def test_a_changed_kernel_source_removes_the_cache_once(tmp_path):
    pkg = fake_package(tmp_path)
    assert NC.keep_in_step(pkg, environ={}) == 3  # no digest yet: the cache is not trusted
    assert cache_files(pkg) == set() and (pkg / "__pycache__/plain.cpython-311.pyc").exists()
    (pkg / "__pycache__/kernel.f-3.py311.nbi").write_bytes(b"x")  # numba fills it again
    assert NC.keep_in_step(pkg, environ={}) == 0  # same sources: kept
    assert cache_files(pkg) == {"kernel.f-3.py311.nbi"}
    (pkg / "plain.py").write_text("X = 2\n")  # not a kernel: kept
    assert NC.keep_in_step(pkg, environ={}) == 0
    (pkg / "methods" / "loop.py").write_text("from numba import njit\n# edited\n")
    assert NC.keep_in_step(pkg, environ={}) == 1  # a callee in another file: all of it goes
    assert cache_files(pkg) == set()
    assert (pkg / "__pycache__" / NC.DIGEST_FILE).read_text().strip() == NC.sources_digest(pkg)


def test_a_cache_elsewhere_or_a_read_only_package_is_left_alone(tmp_path):
    pkg = fake_package(tmp_path)
    assert NC.keep_in_step(pkg, environ={"NUMBA_CACHE_DIR": str(tmp_path / "c")}) == 0
    assert len(cache_files(pkg)) == 3 and not (pkg / "__pycache__" / NC.DIGEST_FILE).exists()
    if os.geteuid() == 0:
        pytest.skip("root writes to a read-only folder")
    pkg.chmod(0o555)
    try:
        assert NC.keep_in_step(pkg, environ={}) == 0 and len(cache_files(pkg)) == 3
    finally:
        pkg.chmod(0o755)


def test_the_installed_package_has_a_digest_that_matches_its_sources():
    """Importing vibrocontact wrote the digest of these sources (tests never see a stale one)."""
    record = NC.PACKAGE / "__pycache__" / NC.DIGEST_FILE
    if "NUMBA_CACHE_DIR" in os.environ:
        pytest.skip("the cache is elsewhere")
    assert record.read_text().strip() == NC.sources_digest()
