"""Live widgets work in JupyterLab: run a notebook, see a drawn figure, move a slider, see it change.

A JupyterLab server serves a copy of each notebook's folder, so the repository's notebooks
are never saved over. It runs as an ordinary user: the current one, or, when the tests run
as root, the system user ``vibrocontact-test`` (created with ``useradd --system`` if it is
missing; ``nobody`` if it cannot be). Its HOME, Jupyter, IPython, matplotlib and numba
directories are a fresh directory owned by that user (numba's compiled kernels are copied
there from the source tree's cache, so the kernel starts warm). It listens on 127.0.0.1
only, its token is read from a 0600 file (``JUPYTER_TOKEN_FILE``), never from the command
line or the environment, and it is stopped by its process group at the end. Only if no
unprivileged user can run the package does it fall back to ``--allow-root``, with a warning.

Headless Chromium opens each notebook, runs all cells, and checks the IMAGE below each
widget: after Run All it is a drawn figure (its pixels vary), the callback ran once (the
text did not change while the page settled), and after three right-arrow presses on the
first slider the readout, the text and the picture all changed.

To check another notebook, add its path to LIVE_NOTEBOOKS (relative to the repository
root). It must have at least one vibrocontact.display.interact widget.
"""

from __future__ import annotations

import base64
import io
import os
import pwd
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
import warnings
from pathlib import Path

import numpy as np
import pytest

from .conftest import ROOT, SCREENSHOTS

LIVE_NOTEBOOKS = [
    "tests/browser/fixtures/live_interact.ipynb",
    # the scenes' views, drawn once and updated in place (interact(ReplayView(), ...))
    "tests/browser/fixtures/live_ukp_view.ipynb",
    "tests/browser/fixtures/live_vibromotor_view.ipynb",
    "book/ukp.ipynb",  # the UKP replay: the printed step and the plot follow the slider
    "book/vibromotor.ipynb",  # the vibromotor view
]

#: The unprivileged user the server runs as when the tests run as root.
TEST_USER = "vibrocontact-test"
SERVER_START_TIMEOUT = 120  # s
KERNEL_TIMEOUT = 900_000  # ms, for a notebook's "run all" (sweeps of a fresh user cache)
OUTPUT_TIMEOUT = 120_000  # ms, for the output to follow the slider
#: Standard deviation of the grey levels (0..255) above which an image is a drawn figure;
#: a blank or single-colour image has 0, the book's figures have 40 or more.
BLANK_STD = 8.0
#: Environment passed on to the server (nothing else of the test's environment is).
PASSED_ENV = ("PATH", "LANG", "LC_ALL", "TZ", "VIBROCONTACT_CHROMIUM")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _closed_directory(account: pwd.struct_passwd, path: Path) -> Path | None:
    """The first directory above ``path`` that ``account`` may not enter (no x bit for it)."""
    for directory in reversed(path.parents):
        info = directory.stat()
        if info.st_uid == account.pw_uid:
            bit = 0o100
        elif info.st_gid == account.pw_gid:
            bit = 0o010
        else:
            bit = 0o001
        if not info.st_mode & bit:
            return directory
    return None


def _cannot_import_package(account: pwd.struct_passwd, env: dict) -> str | None:
    """Why ``account`` cannot import the package and JupyterLab from this venv (None: it can)."""
    closed = _closed_directory(account, Path(sys.executable).absolute())
    if closed is not None:  # e.g. a clone made inside a private (0700) directory
        return (f"{account.pw_name} cannot enter {closed} (mode {closed.stat().st_mode & 0o777:o}),"
                f" above this venv's {sys.executable}: clone the repository where other users"
                f" can reach it, or `chmod o+x {closed}`")
    try:
        probe = subprocess.run([sys.executable, "-c", "import vibrocontact, jupyterlab"],
                               user=account.pw_uid, group=account.pw_gid, extra_groups=[],
                               env=env, cwd="/", capture_output=True, text=True, timeout=300)
    except OSError as error:
        return f"{account.pw_name} cannot run {sys.executable}: {error}"
    if probe.returncode != 0:
        return f"{account.pw_name} cannot import the package: {probe.stderr.strip()[-500:]}"
    return None


def _unprivileged_account(home: Path, env: dict):
    """``(account, note)``: the user to run the server as; ``None``: this process's user,
    ``"root"``: none could be had. ``home`` (the server's directory) is handed to the user."""
    if os.geteuid() != 0:
        return None, f"as the current user (uid {os.geteuid()})"
    try:
        pwd.getpwnam(TEST_USER)
    except KeyError:
        if shutil.which("useradd"):
            subprocess.run(["useradd", "--system", "--no-create-home", "--home-dir",
                            "/nonexistent", "--shell", "/usr/sbin/nologin", TEST_USER],
                           check=False, capture_output=True)
    reasons = []
    for name in (TEST_USER, "nobody"):
        try:
            account = pwd.getpwnam(name)
        except KeyError:
            reasons.append(f"no user {name}")
            continue
        _chown_tree(home, account)
        reason = _cannot_import_package(account, env)
        if reason is None:
            return account, f"as the unprivileged user {name} (uid {account.pw_uid})"
        reasons.append(reason)
    _chown_tree(home, pwd.getpwuid(0))
    return "root", ("as root with --allow-root: no unprivileged user could run the package ("
                    + "; ".join(reasons) + ")")


def _copy_numba_cache(target: Path) -> None:
    """The source tree's numba cache, laid out as NUMBA_CACHE_DIR expects it."""
    import hashlib

    package = ROOT / "src" / "vibrocontact"
    for cache in package.rglob("__pycache__"):
        files = [f for f in cache.iterdir() if f.suffix in (".nbi", ".nbc")]
        if not files:
            continue
        source_dir = str(cache.parent.resolve())
        sub = target / f"{os.path.basename(source_dir)}_{hashlib.sha1(source_dir.encode()).hexdigest()}"
        sub.mkdir(parents=True, exist_ok=True)
        for f in files:
            shutil.copy2(f, sub / f.name)


def _chown_tree(path: Path, account) -> None:
    for p in [path, *path.rglob("*")]:
        os.chown(p, account.pw_uid, account.pw_gid, follow_symlinks=False)


def _descendants(pid: int) -> list[int]:
    """PIDs of the processes below ``pid`` (from /proc)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def _request(url: str, token: str):
    request = urllib.request.Request(url, headers={"Authorization": f"token {token}"})
    return urllib.request.urlopen(request, timeout=5)


@pytest.fixture(scope="module")
def jupyterlab():
    """Start JupyterLab on a copy, as an ordinary user; yield its facts; stop it by its PID."""
    base_env = {k: os.environ[k] for k in PASSED_ENV if k in os.environ}
    home = Path(tempfile.mkdtemp(prefix="vibrocontact-lab-"))  # 0700
    work = home / "work"
    work.mkdir()
    token = secrets.token_hex(24)
    token_file = home / "token"
    token_file.write_text(token)
    token_file.chmod(0o600)
    _copy_numba_cache(home / "numba")
    # every cell laid out (no windowing), so a widget far down the notebook can be inspected
    tracker = home / "settings" / "@jupyterlab" / "notebook-extension"
    tracker.mkdir(parents=True)
    (tracker / "tracker.jupyterlab-settings").write_text('{"windowingMode": "none"}')
    notices = home / "settings" / "@jupyterlab" / "apputils-extension"
    notices.mkdir(parents=True)  # no news pop-up over the widgets (and no request for news)
    (notices / "notification.jupyterlab-settings").write_text('{"fetchNews": "false"}')
    env = dict(
        base_env,
        HOME=str(home),
        JUPYTER_TOKEN_FILE=str(token_file),
        JUPYTER_CONFIG_DIR=str(home / "config"),
        JUPYTER_DATA_DIR=str(home / "data"),
        JUPYTER_RUNTIME_DIR=str(home / "runtime"),
        JUPYTERLAB_SETTINGS_DIR=str(home / "settings"),
        JUPYTERLAB_WORKSPACES_DIR=str(home / "workspaces"),
        IPYTHONDIR=str(home / "ipython"),
        MPLCONFIGDIR=str(home / "matplotlib"),
        NUMBA_CACHE_DIR=str(home / "numba"),
        XDG_CACHE_HOME=str(home / "cache"),
        VIBROCONTACT_CACHE=str(home / "cache" / "vibrocontact"),
    )  # no VIBROCONTACT_BOOK_BUILD (live widgets), no MPLBACKEND (the inline backend)
    account, note = _unprivileged_account(home, env)
    if account == "root":
        warnings.warn(f"JupyterLab runs {note}", UserWarning, stacklevel=1)
    print(f"JupyterLab runs {note}")
    port = _free_port()
    command = [sys.executable, "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1",
               f"--port={port}", "--ServerApp.port_retries=0", f"--ServerApp.root_dir={work}",
               "--LabApp.expose_app_in_browser=True", "--LabApp.news_url=None",
               "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
               "--LabApp.extension_manager=readonly"]
    as_user = {}
    if account == "root":
        command.append("--allow-root")
    elif account is not None:
        as_user = dict(user=account.pw_uid, group=account.pw_gid, extra_groups=[])
    log_path = home / "jupyterlab.log"
    log = open(log_path, "w")
    server = subprocess.Popen(command, cwd=work, env=env, stdout=log,
                              stderr=subprocess.STDOUT, start_new_session=True, umask=0o077,
                              **as_user)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        while True:
            if server.poll() is not None:
                pytest.fail(f"JupyterLab exited ({server.returncode}):\n"
                            + log_path.read_text()[-3000:])
            try:
                with _request(f"{base}/api/status", token):
                    break
            except OSError:
                if time.monotonic() > deadline:
                    pytest.fail(f"JupyterLab did not answer within {SERVER_START_TIMEOUT} s:\n"
                                + log_path.read_text()[-3000:])
                time.sleep(0.5)
        yield dict(base=base, token=token, work=work, home=home, pid=server.pid,
                   account=account, note=note)
    finally:
        below = _descendants(server.pid)
        try:
            os.killpg(server.pid, signal.SIGTERM)  # its own group: the server shuts its kernels
            server.wait(timeout=30)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            try:
                os.killpg(server.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            server.wait(timeout=10)
        for pid in below:  # kernels run in sessions of their own; stop any left, by PID
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        log.close()
        shutil.rmtree(home, ignore_errors=True)


@pytest.mark.browser
def test_server_is_unprivileged_local_and_its_token_on_no_command_line(jupyterlab,
                                                                        browser_context):
    """While the server (and a kernel, and Chromium) run, no process's command line holds the
    token; the server runs as an ordinary user and only on 127.0.0.1."""
    base, token = jupyterlab["base"], jupyterlab["token"]
    # start a kernel too, so its command line is among those checked
    request = urllib.request.Request(f"{base}/api/kernels", data=b"{}", method="POST",
                                     headers={"Authorization": f"token {token}",
                                              "Content-Type": "application/json"})
    with urllib.request.urlopen(request, timeout=60) as response:
        kernel_id = __import__("json").loads(response.read())["id"]
    try:
        checked = 0
        for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
            try:
                text = cmdline.read_bytes()
            except OSError:  # gone, or not ours to read
                continue
            checked += 1
            assert token.encode() not in text, f"token on the command line of {cmdline.parent}"
        assert checked > 3
        assert _descendants(jupyterlab["pid"]), "the kernel did not start under the server"
    finally:
        delete = urllib.request.Request(f"{base}/api/kernels/{kernel_id}", method="DELETE",
                                        headers={"Authorization": f"token {token}"})
        urllib.request.urlopen(delete, timeout=60).close()
    status = Path(f"/proc/{jupyterlab['pid']}/status").read_text()
    uid = int(next(line for line in status.splitlines() if line.startswith("Uid:")).split()[1])
    if jupyterlab["account"] == "root":
        pytest.fail(f"JupyterLab had to run {jupyterlab['note']}")
    assert uid != 0, f"JupyterLab runs as root: {jupyterlab['note']}"
    # bound to the loopback address only: the server's listening socket is 127.0.0.1
    port = int(base.rsplit(":", 1)[1])
    listening = [line.split() for line in Path("/proc/net/tcp").read_text().splitlines()[1:]]
    local = {fields[1] for fields in listening if fields[3] == "0A"}  # 0A: LISTEN
    assert f"0100007F:{port:04X}" in local and f"00000000:{port:04X}" not in local
    assert not any(a.endswith(f":{port:04X}") for a in
                   (f[1] for f in (line.split() for line in
                                   Path("/proc/net/tcp6").read_text().splitlines()[1:])
                    if f[3] == "0A"))
    # the token file and the server's home are the user's alone
    assert (jupyterlab["home"] / "token").stat().st_mode & 0o077 == 0


KERNEL_IDLE = """() => {
    const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;
    const kernel = w && w.sessionContext && w.sessionContext.session
                   && w.sessionContext.session.kernel;
    return !!kernel && kernel.connectionStatus === 'connected' && kernel.status === 'idle';
}"""

# text of the first error output in the notebook, or null
FIRST_ERROR = """(() => {
    const e = document.querySelector(
        '.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"]');
    return e && /Traceback|Error/.test(e.innerText) ? e.innerText.slice(-2000) : null;
})()"""

INTERACT_OUTPUT = """(box) => {
    const out = box.querySelector('.widget-output, .jupyter-widgets-output-area');
    if (!out) return null;
    const img = out.querySelector('img');
    // textContent, not innerText: JupyterLab does not lay out cells scrolled out of its
    // window, and innerText of an element that is not laid out is empty
    return {text: out.textContent.trim(), image: img ? img.getAttribute('src') : null,
            readout: (box.querySelector('.widget-readout') || {}).textContent || null};
}"""


def _settled_output(page, handle, quiet_s=3.0):
    """The widget's output once the kernel is idle and it stopped changing."""
    deadline = time.monotonic() + OUTPUT_TIMEOUT / 1000
    last, since = None, time.monotonic()
    while time.monotonic() < deadline:
        now = page.evaluate(INTERACT_OUTPUT, handle)
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet_s and page.evaluate(KERNEL_IDLE):
            return now
        page.wait_for_timeout(250)
    pytest.fail(f"widget output still changing after {OUTPUT_TIMEOUT / 1000} s: {last}")


def _pixels(src: str | None) -> np.ndarray:
    """Grey levels of a ``data:image/png;base64,...`` image."""
    from PIL import Image

    assert src and src.startswith("data:image/png;base64,"), f"no PNG image: {str(src)[:80]}"
    png = base64.b64decode(src.split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)


def _assert_drawn(pixels: np.ndarray, what: str) -> None:
    assert pixels.size > 100 * 100, f"{what}: image of only {pixels.shape}"
    assert pixels.std() > BLANK_STD, (
        f"{what}: the image is blank (grey-level std {pixels.std():.2f} <= {BLANK_STD})")


@pytest.mark.browser
@pytest.mark.parametrize("notebook", LIVE_NOTEBOOKS)
def test_slider_changes_the_drawn_figure(jupyterlab, browser_context, notebook):
    base, token, work = jupyterlab["base"], jupyterlab["token"], jupyterlab["work"]
    source = ROOT / notebook
    assert source.is_file(), f"{notebook} is in LIVE_NOTEBOOKS but does not exist"
    folder = work / source.parent.name
    if not folder.exists():
        shutil.copytree(source.parent, folder,
                        ignore=shutil.ignore_patterns(".ipynb_checkpoints", "_build"))
        if isinstance(jupyterlab["account"], pwd.struct_passwd):
            _chown_tree(folder, jupyterlab["account"])
    page = browser_context.new_page()
    shots = SCREENSHOTS / "live"
    shots.mkdir(parents=True, exist_ok=True)
    try:
        # a workspace of its own: the tabs of the notebooks opened before are not restored
        page.goto(f"{base}/lab/workspaces/{source.stem}/tree/{folder.name}/{source.name}"
                  f"?reset&token={token}", wait_until="load")
        page.wait_for_function(KERNEL_IDLE, timeout=KERNEL_TIMEOUT)
        page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
        # wait for the widget, or stop at the first cell that raised
        page.wait_for_function(
            f"() => document.querySelector('.widget-interact') || {FIRST_ERROR}",
            timeout=KERNEL_TIMEOUT)
        error = page.evaluate(f"() => {FIRST_ERROR}")
        assert error is None, f"a cell of {notebook} raised:\n{error}"
        box = page.locator(".widget-interact").first
        handle = box.element_handle()
        # as a reader would, before moving a slider
        page.wait_for_function("(box) => { box.scrollIntoView({block: 'center'}); "
                               "return box.getBoundingClientRect().height > 0; }",
                               arg=handle, timeout=KERNEL_TIMEOUT)
        box.wait_for(state="visible", timeout=KERNEL_TIMEOUT)
        page.wait_for_function(
            f"(box) => {{ const o = ({INTERACT_OUTPUT})(box); return o && o.text && o.image; }}",
            arg=handle, timeout=OUTPUT_TIMEOUT)
        first = page.evaluate(INTERACT_OUTPUT, handle)
        page.wait_for_function(KERNEL_IDLE, timeout=KERNEL_TIMEOUT)
        before = _settled_output(page, handle)
        box.screenshot(path=str(shots / f"{source.stem}-before.png"))

        slider = box.locator(".noUi-handle, .slider-handle, input[type=range]").first
        slider.focus()
        for _ in range(3):
            page.keyboard.press("ArrowRight")
        page.wait_for_function(
            f"""([box, old]) => {{
                const o = ({INTERACT_OUTPUT})(box);
                return o && o.text && o.image && o.text !== old.text && o.image !== old.image;
            }}""",
            arg=[handle, before], timeout=OUTPUT_TIMEOUT)
        # each key press re-runs the function; wait until the last run has drawn
        after = _settled_output(page, handle)
        box.screenshot(path=str(shots / f"{source.stem}-after.png"))
    except Exception:
        page.screenshot(path=str(shots / f"{source.stem}-failed.png"), full_page=True)
        raise
    finally:
        page.close()

    # after Run All: one run (nothing re-ran it while the page settled), a drawn figure
    assert before == first, f"the widget ran again on load:\n{first['text']}\n{before['text']}"
    shown = _pixels(before["image"])
    _assert_drawn(shown, f"{notebook} after Run All")
    # after the slider move: a new readout, text and picture, still drawn
    moved = _pixels(after["image"])
    _assert_drawn(moved, f"{notebook} after a slider move")
    assert after["readout"] != before["readout"]
    assert after["text"] != before["text"]
    changed = shown.shape != moved.shape or np.abs(shown - moved).mean() > 0.01
    assert changed, f"{notebook}: the picture did not change when the slider moved"
    if source.name == "live_interact.ipynb":
        # the fixture prints area = a/3 and the number of calls: one on load, then at most
        # one per key press (the front end sends only the latest value while the kernel
        # is busy, so presses may merge)
        amplitude = float(after["readout"])
        assert amplitude == pytest.approx(1.0 + 3 * 0.25)
        assert before["text"] == "area = 0.3333 (call 1)"
        area, calls = re.fullmatch(r"area = ([0-9.]+) \(call (\d+)\)", after["text"]).groups()
        assert area == f"{amplitude / 3:.4f}" and 2 <= int(calls) <= 4
