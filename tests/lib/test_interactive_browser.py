"""The gain slider in a real JupyterLab: dragging it in headless Chromium moves the roots.

The test starts ``jupyter lab`` on 127.0.0.1 (a free port, a token, a temporary notebook and
configuration directory, no browser of its own) and Debian's ``/usr/bin/chromium`` headless with
its DevTools port, and drives Chromium over the DevTools protocol with a small client on
``websocket-client`` (in the ``test`` extra; JupyterLab runs from its own environment, ``.venv-lab``;
``.ci/run`` installs chromium). It opens a notebook that shows a slider, runs it, takes a
screenshot, drags the slider's handle with the mouse, takes another, and checks through the
kernel that the slider's gain and closed-loop roots changed, and that the two screenshots differ.
Every process it starts is stopped at the end.
"""

from __future__ import annotations

import base64
import contextlib
import io
import json
import os
import secrets
import signal
import socket
import subprocess
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import matplotlib.image
import nbformat
import numpy as np
import pytest

pytestmark = [pytest.mark.browser, pytest.mark.kernel]
CHROMIUM = "/usr/bin/chromium"
# Generous limits for a loaded 2-core machine: they guard against hanging, nothing is timed.
START_TIMEOUT = 300.0
STEP_TIMEOUT = 240.0
SCREENSHOTS = os.environ.get("ROOTLOCUS_SCREENSHOT_DIR")


def _require(module: str) -> None:
    try:
        __import__(module)
    except ModuleNotFoundError:
        if os.environ.get("CI") == "true":
            pytest.fail(f"{module} is missing in CI; it is in the kit's test extra")
        pytest.skip(f"{module} is not installed (pip install 'rootlocus-kit[test]')")


def _lab_python() -> str:
    """The Python of JupyterLab's own environment (``kit.py test`` sets it up and names it)."""
    python = os.environ.get("ROOTLOCUS_LAB_PYTHON", "")
    if python and os.access(python, os.X_OK):
        return python
    if os.environ.get("CI") == "true":
        pytest.fail("CI needs JupyterLab's environment: run the tests with 'python3 kit.py test', "
                    "which sets up .venv-lab and names it in ROOTLOCUS_LAB_PYTHON")
    pytest.skip("JupyterLab's environment is not set up (python3 kit.py test sets up .venv-lab "
                "where chromium is installed)")


def _chromium() -> str:
    if os.path.exists(CHROMIUM):
        return CHROMIUM
    if os.environ.get("CI") == "true":
        pytest.fail(f"{CHROMIUM} is missing in CI; .ci/run installs Debian's chromium")
    pytest.skip("Debian's chromium is not installed here")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _wait(what: str, predicate: Any, timeout: float = STEP_TIMEOUT, every: float = 0.5) -> Any:
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"gave up waiting for {what}")
        time.sleep(every)


def _stop(process: subprocess.Popen[bytes]) -> None:
    """Terminate a process started in its own session, and everything in its group."""
    if process.poll() is not None:
        return
    try:
        os.killpg(process.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    try:
        process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=20)


class DevTools:
    """A minimal Chrome DevTools Protocol client for one page."""

    def __init__(self, url: str) -> None:
        import websocket

        self._socket = websocket.create_connection(url, timeout=STEP_TIMEOUT, suppress_origin=True)
        self._next = 0

    def call(self, method: str, **params: Any) -> dict[str, Any]:
        self._next += 1
        number = self._next
        self._socket.send(json.dumps({"id": number, "method": method, "params": params}))
        while True:
            message = json.loads(self._socket.recv())
            if message.get("id") == number:
                if "error" in message:
                    raise AssertionError(f"{method} failed: {message['error']}")
                return message.get("result", {})

    def evaluate(self, expression: str) -> Any:
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True,
                           awaitPromise=True)
        if "exceptionDetails" in result:
            raise AssertionError(f"{expression[:80]!r} raised {result['exceptionDetails']}")
        return result["result"].get("value")

    def screenshot(self) -> np.ndarray:
        data = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
        return matplotlib.image.imread(io.BytesIO(data), format="png")[..., :3]

    def close(self) -> None:
        self._socket.close()


# The notebook panel in JupyterLab's main area (exposed with --LabApp.expose_app_in_browser).
PANEL = ("(window.jupyterapp && Array.from(window.jupyterapp.shell.widgets('main'))"
         ".find(w => w.sessionContext))")

NOTEBOOK_CELLS = [
    "import numpy as np\n"
    "import rootlocus as rl\n"
    "from rootlocus import OpenLoop, s\n"
    "loop = OpenLoop(num=s + 3, den=s * (s + 1) * (s + 5))\n"
    "slider = rl.gain_slider(loop, gains=(0.1, 100.0), value=0.5, times=np.linspace(0, 6, 301))\n"
    "slider",
    "import json\n"
    "print('STATE', json.dumps({'gain': slider.state.gain,\n"
    "                           'roots': [[r.real, r.imag] for r in slider.state.roots]}))",
]


@pytest.fixture
def lab(tmp_path: Path) -> Iterator[dict[str, Any]]:
    """A JupyterLab server on 127.0.0.1 serving a temporary directory with the slider notebook,
    and a headless Chromium to drive."""
    _require("ipywidgets")
    _require("websocket")
    with running_lab(tmp_path, _chromium()) as servers:
        yield servers


@contextlib.contextmanager
def running_lab(tmp_path: Path, chromium: str) -> Iterator[dict[str, Any]]:
    """Start JupyterLab and Chromium; stop both (and the kernels) on leaving."""
    lab_python = _lab_python()
    root = tmp_path / "notebooks"
    root.mkdir()
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in NOTEBOOK_CELLS])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nbformat.write(nb, root / "slider.ipynb")
    notification = tmp_path / "settings" / "@jupyterlab" / "apputils-extension"
    notification.mkdir(parents=True)
    (notification / "notification.jupyterlab-settings").write_text('{"fetchNews": "false"}')
    port, token = _free_port(), secrets.token_hex(16)
    env = dict(os.environ)
    env.update({
        "JUPYTER_CONFIG_DIR": str(tmp_path / "config"), "JUPYTER_RUNTIME_DIR": str(tmp_path / "runtime"),
        "IPYTHONDIR": str(tmp_path / "ipython"), "MPLBACKEND": "Agg",
        "PATH": f"{Path(lab_python).parent}{os.pathsep}{env.get('PATH', '')}",
    })
    env.pop("JPY_PARENT_PID", None)
    server = subprocess.Popen(
        [lab_python, "-m", "jupyterlab", "--no-browser", "--ServerApp.ip=127.0.0.1",
         f"--ServerApp.port={port}", "--ServerApp.port_retries=0",
         f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}",
         "--LabApp.expose_app_in_browser=True", f"--LabApp.workspaces_dir={tmp_path / 'ws'}",
         f"--LabApp.user_settings_dir={tmp_path / 'settings'}",
         "--LabApp.news_url=", "--ServerApp.open_browser=False",
         *(["--allow-root"] if os.geteuid() == 0 else [])],
        cwd=root, env=env, stdout=(tmp_path / "lab.log").open("wb"), stderr=subprocess.STDOUT,
        start_new_session=True)
    debug_port = _free_port()
    browser = None
    try:
        base = f"http://127.0.0.1:{port}"

        def up() -> bool:
            try:
                with urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=5):
                    return True
            except OSError:
                return server.poll() is not None and pytest.fail(
                    "jupyter lab exited:\n" + (tmp_path / "lab.log").read_text()[-3000:])

        _wait("jupyter lab to answer", up, START_TIMEOUT)
        browser = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--remote-debugging-port={debug_port}", "--remote-allow-origins=*",
             f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1400,1000", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)

        def page_socket() -> str | None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{debug_port}/json/list",
                                            timeout=5) as answer:
                    pages = [t for t in json.load(answer) if t.get("type") == "page"]
            except OSError:
                return None
            return pages[0]["webSocketDebuggerUrl"] if pages else None

        socket_url = _wait("chromium's DevTools", page_socket, START_TIMEOUT)
        yield {"base": base, "token": token, "socket": socket_url, "log": tmp_path / "lab.log"}
    finally:
        if browser is not None:
            _stop(browser)
        try:  # end the kernels through the server first, then the server
            request = urllib.request.Request(f"http://127.0.0.1:{port}/api/kernels?token={token}")
            with urllib.request.urlopen(request, timeout=10) as answer:
                for kernel in json.load(answer):
                    urllib.request.urlopen(urllib.request.Request(
                        f"http://127.0.0.1:{port}/api/kernels/{kernel['id']}?token={token}",
                        method="DELETE"), timeout=30).close()
        except OSError:
            pass
        _stop(server)


def _state(tools: DevTools) -> dict[str, Any]:
    """Run the notebook's second cell again and read the state it prints (from the kernel)."""
    read = ("(() => { const cells = document.querySelectorAll('.jp-Notebook .jp-Cell');"
            " const area = cells[1] && cells[1].querySelector('.jp-OutputArea');"
            " const prompt = cells[1] && cells[1].querySelector('.jp-InputPrompt');"
            " return [area ? area.innerText : '', prompt ? prompt.innerText : '']; })()")
    _, previous = tools.evaluate(read)
    tools.evaluate(f"(() => {{ const panel = {PANEL};"
                   " window.jupyterapp.shell.activateById(panel.id);"
                   " panel.content.activeCellIndex = 1;"
                   " return window.jupyterapp.commands.execute('notebook:run-cell'); })()")

    def printed() -> str | None:
        output, prompt = tools.evaluate(read)
        done = prompt != previous and "*" not in prompt and any(c.isdigit() for c in prompt)
        return output if done and "STATE" in output else None

    line = _wait("the state cell's new output", printed)
    return json.loads(line[line.index("STATE") + len("STATE"):].strip().splitlines()[0])


def test_dragging_the_slider_in_jupyterlab_moves_the_roots(lab: dict[str, Any]) -> None:
    tools = DevTools(lab["socket"])
    try:
        tools.call("Page.enable")
        tools.call("Page.navigate", url=f"{lab['base']}/lab/tree/slider.ipynb?token={lab['token']}")
        _wait("JupyterLab and the notebook's kernel", lambda: tools.evaluate(
            f"(() => {{ const panel = {PANEL};"
            " const kernel = panel && panel.sessionContext.session"
            " && panel.sessionContext.session.kernel;"
            " return !!(kernel && kernel.connectionStatus === 'connected'"
            " && kernel.status === 'idle'); })()"), START_TIMEOUT)
        tools.evaluate(f"(() => {{ window.jupyterapp.shell.activateById({PANEL}.id);"
                       " return window.jupyterapp.commands.execute('notebook:run-all-cells'); })()")
        _wait("the slider widget and its picture", lambda: tools.evaluate(
            "(() => { const img = document.querySelector('.jupyter-widgets img');"
            " return !!(document.querySelector('.noUi-handle') && img && img.complete"
            " && img.naturalWidth > 0); })()"))
        before = _state(tools)
        time.sleep(1.0)                       # let the picture settle before the screenshot
        first = tools.screenshot()

        table = tools.evaluate("document.querySelector('.widget-html-content').innerText")
        handle = tools.evaluate(
            "(() => { const h = document.querySelector('.noUi-handle');"
            " h.scrollIntoView({block: 'center'}); const r = h.getBoundingClientRect();"
            " return [r.x + r.width / 2, r.y + r.height / 2]; })()")
        x, y = handle
        tools.call("Input.dispatchMouseEvent", type="mouseMoved", x=x, y=y)
        tools.call("Input.dispatchMouseEvent", type="mousePressed", x=x, y=y, button="left",
                   clickCount=1)
        for step in range(1, 21):
            tools.call("Input.dispatchMouseEvent", type="mouseMoved", x=x + 12 * step, y=y,
                       button="left", buttons=1)
        tools.call("Input.dispatchMouseEvent", type="mouseReleased", x=x + 240, y=y,
                   button="left", clickCount=1)
        _wait("the table to show the new gain", lambda: tools.evaluate(
            "document.querySelector('.widget-html-content').innerText") != table)
        _wait("the new picture", lambda: tools.evaluate(
            "(() => { const img = document.querySelector('.jupyter-widgets img');"
            " return img.complete && img.naturalWidth > 0; })()"))
        after = _state(tools)
        time.sleep(1.0)
        second = tools.screenshot()
    finally:
        tools.close()

    if SCREENSHOTS:
        Path(SCREENSHOTS).mkdir(parents=True, exist_ok=True)
        matplotlib.image.imsave(Path(SCREENSHOTS) / "slider_before.png", first)
        matplotlib.image.imsave(Path(SCREENSHOTS) / "slider_after.png", second)
    # through the kernel: the slider moved to a larger gain and the closed-loop roots with it
    assert before["gain"] == pytest.approx(0.5)
    assert after["gain"] > 0.5
    roots_before = np.array([complex(*r) for r in before["roots"]])
    roots_after = np.array([complex(*r) for r in after["roots"]])
    expected = np.roots(np.polyadd([1.0, 6.0, 5.0, 0.0], after["gain"] * np.array([1.0, 3.0])))
    np.testing.assert_allclose(np.sort_complex(roots_after), np.sort_complex(expected), rtol=1e-9)
    assert np.abs(np.sort_complex(roots_after) - np.sort_complex(roots_before)).max() > 1e-2
    # and on the screen: the two screenshots differ, in more than a few pixels
    assert first.shape == second.shape and first.std() > 0.05
    changed = np.abs(first - second).max(axis=2) > 0.1
    assert changed.sum() > 500
