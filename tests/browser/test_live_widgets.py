"""Live widgets work in JupyterLab: run a notebook, move a slider, see new output.

A JupyterLab server (token-protected, 127.0.0.1, throwaway config and runtime
directories) serves a copy of each notebook's folder, so the repository's
notebooks are never saved over. Headless Chromium opens the notebook, runs all
cells, presses the right-arrow key on the first slider handle, and checks that
the printed text and the image below the widget both changed.

To check another notebook, add its path to LIVE_NOTEBOOKS (relative to the
repository root). It must have at least one vibrocontact.display.interact (or
ipywidgets) slider whose output shows text and an image.
"""

from __future__ import annotations

import os
import re
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from .conftest import ROOT

LIVE_NOTEBOOKS = [
    "tests/browser/fixtures/live_interact.ipynb",
    "book/ukp.ipynb",  # the UKP scene: the printed step and the plot follow the slider
    "book/vibromotor.ipynb",  # the vibromotor view
]

SERVER_START_TIMEOUT = 90  # s
KERNEL_TIMEOUT = 120_000  # ms, for a notebook's "run all"
OUTPUT_TIMEOUT = 60_000  # ms, for the output to follow the slider


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def jupyterlab(tmp_path):
    """Start JupyterLab on a copy; yield (base_url, token, notebook dir); stop it."""
    work = tmp_path / "work"
    work.mkdir()
    home = tmp_path / "jupyter"
    env = dict(os.environ)
    env.pop("VIBROCONTACT_BOOK_BUILD", None)  # live widgets, not static snapshots
    env.pop("MPLBACKEND", None)  # the kernel's inline backend, so plots are shown
    env.update(
        JUPYTER_CONFIG_DIR=str(home / "config"),
        JUPYTER_RUNTIME_DIR=str(home / "runtime"),
        JUPYTERLAB_SETTINGS_DIR=str(home / "settings"),
        JUPYTERLAB_WORKSPACES_DIR=str(home / "workspaces"),
    )
    token = secrets.token_hex(16)
    port = _free_port()
    log = open(tmp_path / "jupyterlab.log", "w")
    server = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1",
         f"--port={port}", "--ServerApp.port_retries=0",
         f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={work}",
         "--LabApp.expose_app_in_browser=True",
         "--LabApp.news_url=None",
         "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
         "--LabApp.extension_manager=readonly",
         *(["--allow-root"] if hasattr(os, "geteuid") and os.geteuid() == 0 else [])],
        cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        while True:
            if server.poll() is not None:
                pytest.fail(f"JupyterLab exited ({server.returncode}):\n"
                            + (tmp_path / "jupyterlab.log").read_text()[-3000:])
            try:
                with urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=5):
                    break
            except OSError:
                if time.monotonic() > deadline:
                    pytest.fail("JupyterLab did not answer within "
                                f"{SERVER_START_TIMEOUT} s:\n"
                                + (tmp_path / "jupyterlab.log").read_text()[-3000:])
                time.sleep(0.5)
        yield base, token, work
    finally:
        server.terminate()  # SIGTERM: the server shuts its kernels down
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait(timeout=10)
        log.close()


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


def _settled_output(page, handle, quiet_s=1.5):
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


@pytest.mark.browser
@pytest.mark.parametrize("notebook", LIVE_NOTEBOOKS)
def test_slider_changes_the_output(jupyterlab, browser_context, notebook):
    base, token, work = jupyterlab
    source = ROOT / notebook
    assert source.is_file(), f"{notebook} is in LIVE_NOTEBOOKS but does not exist"
    shutil.copytree(source.parent, work / "nb",
                    ignore=shutil.ignore_patterns(".ipynb_checkpoints", "_build"))
    page = browser_context.new_page()
    try:
        page.goto(f"{base}/lab/tree/nb/{source.name}?token={token}", wait_until="load")
        page.wait_for_function(KERNEL_IDLE, timeout=KERNEL_TIMEOUT)
        page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
        # wait for the widget, or stop at the first cell that raised
        page.wait_for_function(
            f"() => document.querySelector('.widget-interact') || {FIRST_ERROR}",
            timeout=KERNEL_TIMEOUT)
        error = page.evaluate(f"() => {FIRST_ERROR}")
        assert error is None, f"a cell of {notebook} raised:\n{error}"
        box = page.locator(".widget-interact").first
        box.wait_for(state="visible", timeout=KERNEL_TIMEOUT)
        box.scroll_into_view_if_needed()  # as a reader would, before moving a slider
        page.wait_for_function(KERNEL_IDLE, timeout=KERNEL_TIMEOUT)
        handle = box.element_handle()
        page.wait_for_function(
            f"(box) => {{ const o = ({INTERACT_OUTPUT})(box); return o && o.text && o.image; }}",
            arg=handle, timeout=OUTPUT_TIMEOUT)
        before = page.evaluate(INTERACT_OUTPUT, handle)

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
    finally:
        page.close()

    assert after["readout"] != before["readout"]
    assert after["text"] != before["text"] and after["image"] != before["image"]
    if source.name == "live_interact.ipynb":
        # the fixture prints area = a/3 for the slider's value a
        amplitude = float(after["readout"])
        assert amplitude == pytest.approx(1.0 + 3 * 0.25)
        assert re.fullmatch(r"area = ([0-9.]+)", after["text"]).group(1) == f"{amplitude / 3:.4f}"
