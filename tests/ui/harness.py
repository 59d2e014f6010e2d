"""The real-browser harness: Voila (or JupyterLab 4, ``LabServer``) serves a notebook
on 127.0.0.1 and Debian's headless Chromium, driven by Python playwright, looks at the
page.

The served notebook's contract, which the tests rely on: it shows one
``StageView`` (``.dwnb-stage-view``) with pages titled "Pattern" (a
``PatternView``), "3D" (a ``MeshView``) and "Edit" (a ``PatternEditor``).
The quickstart notebook (``dwnb.show(pipeline.run(img))``) meets it: its
PipelineView has those pages among the others (Photo, Canonical, Masks, Pose).

Run as a script to refresh the README's screenshot::

    .venv/bin/python tests/ui/harness.py docs/images/quickstart.png
"""
from __future__ import annotations

import io
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "notebooks" / "01_quickstart.ipynb"
CHROMIUM = Path("/usr/bin/chromium")
# As root, software WebGL (SwiftShader), nothing fetched from outside; playwright adds --headless.
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--enable-unsafe-swiftshader"]
VIEWPORT = {"width": 1500, "height": 1100}
# pythreejs 2.4.2 logs this when it sets up a DirectionalLightShadow; nothing is wrong.
HARMLESS_CONSOLE_ERRORS = ("Error setting state: t.on is not a function",)
SERVER_START_S = 60   # Voila up and listening
PAGE_LOAD_S = 600     # the notebook executed (the whole pipeline, drape included) and its widgets rendered
WAIT_S = 20           # any one change to appear on the page
FIRST_CELL_S = 240    # JupyterLab: the kernel has run the notebook's first cell (imports, Pipeline.default)


def missing_requirements() -> str | None:
    """Why the browser tests cannot run here, or None when they can."""
    if not CHROMIUM.exists():
        return (f"Debian's chromium is not installed at {CHROMIUM} (`make test` installs it with apt "
                "where apt is available)")
    for module in ("voila", "playwright", "ipykernel"):
        try:
            __import__(module)
        except ImportError:
            return (f"python package {module!r} is missing (install the ui extra, pip install 'dwnb[ui]', "
                    "as make test does)")
    return None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def jupyter_env(folder: Path) -> dict:
    """The environment with every Jupyter and IPython folder inside ``folder``."""
    env = dict(os.environ)
    for name in ("JUPYTER_CONFIG_DIR", "JUPYTER_DATA_DIR", "JUPYTER_RUNTIME_DIR", "IPYTHONDIR"):
        path = folder / name.lower()
        path.mkdir(parents=True, exist_ok=True)
        env[name] = str(path)
    env["JUPYTER_PLATFORM_DIRS"] = "1"
    return env


class VoilaServer:
    """Voila serving a copy of ``notebook`` from a temporary folder (what the
    notebook writes lands there), on a free port of 127.0.0.1."""

    def __init__(self, notebook: Path = NOTEBOOK):
        self.folder = Path(tempfile.mkdtemp(prefix="dwnb-voila-"))
        shutil.copy(notebook, self.folder / notebook.name)
        # the notebooks' Voila settings (notebooks/voila.json, read from the folder Voila
        # runs in), as a user running Voila in notebooks/ gets them
        shutil.copy(notebook.parent / "voila.json", self.folder / "voila.json")
        self.notebook = notebook.name
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/"
        self.log_path = self.folder / "voila.log"
        self.process: subprocess.Popen | None = None

    def command(self) -> list[str]:
        return [sys.executable, "-m", "voila", self.notebook, "--no-browser", f"--port={self.port}",
                "--Voila.ip=127.0.0.1", "--show_tracebacks=True"]

    def start(self) -> "VoilaServer":
        log = open(self.log_path, "w")
        name = self.command()[2]
        self.process = subprocess.Popen(self.command(), cwd=self.folder, env=jupyter_env(self.folder), stdout=log,
                                        stderr=subprocess.STDOUT)
        deadline = time.monotonic() + SERVER_START_S
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"{name} exited with {self.process.returncode}:\n{self.log()}")
            try:  # listening is enough: a GET would execute the notebook in a kernel of its own
                with socket.create_connection(("127.0.0.1", self.port), timeout=1):
                    return self
            except OSError:
                time.sleep(0.2)
        self.stop()
        raise RuntimeError(f"{name} did not listen on {self.url} within {SERVER_START_S} s:\n{self.log()}")

    def log(self) -> str:
        return self.log_path.read_text(errors="replace") if self.log_path.exists() else ""

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=15)
        shutil.rmtree(self.folder, ignore_errors=True)


class LabServer(VoilaServer):
    """JupyterLab 4 serving a copy of ``notebook`` the same way (no token, 127.0.0.1, the
    Jupyter folders inside the temporary one); ``url`` opens the notebook in the Lab UI,
    whose cells the page then runs through the menu (``Page(..., run_all=True)``)."""

    def __init__(self, notebook: Path = NOTEBOOK):
        super().__init__(notebook)
        self.url = f"http://127.0.0.1:{self.port}/lab/tree/{self.notebook}"

    def server_args(self) -> list[str]:
        """The Jupyter server's options, as JupyterLab and Notebook 7 both take them."""
        return ["--no-browser", f"--port={self.port}", "--ServerApp.ip=127.0.0.1", "--IdentityProvider.token=",
                "--ServerApp.password=", f"--ServerApp.root_dir={self.folder}", "--allow-root"]

    def command(self) -> list[str]:
        return [sys.executable, "-m", "jupyterlab", *self.server_args(), "--LabApp.news_url=None",
                "--LabApp.extension_manager=readonly", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"]

    def state(self) -> str:
        """The server's sessions and kernels (its REST API), for a failure message."""
        import urllib.request

        parts = []
        for path in ("api/sessions", "api/kernels"):
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/{path}", timeout=10) as r:
                    parts.append(f"{path}: {r.read().decode(errors='replace')[:2000]}")
            except Exception as exc:  # noqa: BLE001 - a diagnostic only
                parts.append(f"{path}: {exc!r}")
        return "\n".join(parts)


class NotebookServer(LabServer):
    """Jupyter Notebook 7 (built on JupyterLab's parts: the same menus and cells) serving
    the notebook the same way; ``url`` opens it in Notebook 7's own page."""

    def __init__(self, notebook: Path = NOTEBOOK):
        super().__init__(notebook)
        self.url = f"http://127.0.0.1:{self.port}/notebooks/{self.notebook}"

    def command(self) -> list[str]:
        return [sys.executable, "-m", "notebook", *self.server_args()]


def run_in_app(browser, server: LabServer, app: str) -> "Page":
    """The notebook opened in ``server``'s page and run through its menu; a failure says
    so with the server's sessions, kernels and log (``app`` names it)."""
    try:
        return Page(browser, server.url, run_all=True)
    except Exception as exc:
        raise AssertionError(f"the notebook did not run in {app}: {exc}\n{server.state()}\n"
                             f"log:\n{server.log()[-6000:]}") from exc


def lab_missing_requirements() -> str | None:
    """Why the JupyterLab tests cannot run here, or None when they can."""
    reason = missing_requirements()
    if reason is None:
        try:
            __import__("jupyterlab")
        except ImportError:
            reason = "python package 'jupyterlab' is missing (install the ui extra, pip install 'dwnb[ui]')"
    return reason


def _menu(page, menu: str, item: str) -> None:
    page.keyboard.press("Escape")
    page.locator(".lm-MenuBar-itemLabel", has_text=menu).first.click()
    page.locator(".lm-Menu-itemLabel", has_text=item).first.click()


_QUEUED = """() => [...document.querySelectorAll('.jp-InputPrompt')].some(p => /\\[(\\*|\\d+)\\]/.test(p.textContent))"""
_ONE_RAN = """() => [...document.querySelectorAll('.jp-InputPrompt')].some(p => /\\[\\d+\\]/.test(p.textContent))"""


def run_all_cells(page) -> None:
    """In JupyterLab: wait for the notebook and its kernel, then Run > Run All Cells, and
    wait until the kernel has run a cell. A kernel that takes the cells but runs none
    within FIRST_CELL_S (seen once in a clean-clone `make test`: the cells queued, the
    kernel idle for 6 minutes) is restarted through the menu (Kernel > Restart Kernel and
    Run All Cells), once."""
    page.locator(".jp-Notebook").first.wait_for(state="visible", timeout=PAGE_LOAD_S * 1000)
    page.wait_for_function("""() => {
        const s = document.querySelector('.jp-Notebook-ExecutionIndicator');
        return s !== null && s.getAttribute('data-status') === 'idle'; }""", timeout=PAGE_LOAD_S * 1000)
    for _ in range(3):  # a click the UI was not ready for does nothing: tried again
        _menu(page, "Run", "Run All Cells")
        try:
            page.wait_for_function(_QUEUED, timeout=20_000)
            break
        except Exception:
            continue
    else:
        raise RuntimeError("JupyterLab did not start running the cells (Run > Run All Cells, 3 tries)")
    try:
        page.wait_for_function(_ONE_RAN, timeout=FIRST_CELL_S * 1000)
        return
    except Exception:
        pass
    _menu(page, "Kernel", "Restart Kernel and Run All Cells")
    page.locator(".jp-Dialog .jp-mod-accept").first.click()
    try:
        page.wait_for_function(_ONE_RAN, timeout=FIRST_CELL_S * 1000)
    except Exception:
        raise RuntimeError(f"the JupyterLab kernel took the cells but ran none in {FIRST_CELL_S} s, twice "
                           "(the second time after Kernel > Restart Kernel and Run All Cells)") from None


_ERROR_OUTPUT = '[data-mime-type="application/vnd.jupyter.stderr"]'
_READY_OR_FAILED = f"""() => document.querySelector('.dwnb-stage-view') !== null ||
    [...document.querySelectorAll('{_ERROR_OUTPUT}')].some(e => e.textContent.includes('Traceback'))"""


class Page:
    """A playwright page on the served notebook, recording console errors."""

    def __init__(self, browser, url: str, run_all: bool = False):
        self.page = browser.new_page(viewport=VIEWPORT)
        self.console_errors: list[str] = []
        self.page.on("console", lambda m: self.console_errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.console_errors.append(f"page error: {e}"))
        # Voila's page asks a CDN for Font Awesome; answer it here, offline.
        self.page.route("https://cdn.jsdelivr.net/**",
                        lambda route: route.fulfill(status=200, content_type="text/css", body=""))
        self.page.goto(url, timeout=PAGE_LOAD_S * 1000)
        try:
            if run_all:  # JupyterLab: the cells run when the UI is told to; what the UI logged before is its own
                run_all_cells(self.page)
                self.console_errors.clear()
            # the view, or a cell's traceback (then there is no use waiting for the view)
            self.page.wait_for_function(_READY_OR_FAILED, timeout=PAGE_LOAD_S * 1000)
        except Exception:
            shot = os.environ.get("DWNB_UI_FAILURE_SHOT")  # where to keep a picture of the page, if set
            if shot:
                self.page.screenshot(path=shot)
            raise
        failed = self.page.locator(_ERROR_OUTPUT).filter(has_text="Traceback")
        if failed.count():
            raise RuntimeError("a cell of the notebook failed:\n" + failed.first.inner_text()[-3000:])

    def stage(self):
        return self.page.locator(".dwnb-stage-view").first

    def select_tab(self, title: str) -> None:
        self.stage().locator(".dwnb-stage-tabs .lm-TabBar-tab", has_text=title).first.click()

    def unexpected_console_errors(self) -> list[str]:
        return [e for e in self.console_errors if not any(h in e for h in HARMLESS_CONSOLE_ERRORS)]


def launch_browser(playwright):
    return playwright.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS)


def png_pixels(png: bytes) -> np.ndarray:
    """(h, w, 3) uint8 RGB of a screenshot."""
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def drawn_fraction(pixels: np.ndarray) -> float:
    """Share of pixels that differ from the most common colour (the background)."""
    flat = pixels.reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    background = colours[np.argmax(counts)]
    return float(np.any(np.abs(flat.astype(int) - background) > 8, axis=1).mean())


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    """Share of pixels that differ between two screenshots of the same region."""
    if a.shape != b.shape:
        return 1.0
    return float(np.any(np.abs(a.astype(int) - b.astype(int)) > 24, axis=2).mean())


def wait_until(check, timeout: float = WAIT_S, interval: float = 0.25, what: str = "the condition"):
    """Poll ``check()`` until it returns a truthy value (returned) or ``timeout`` s pass (AssertionError)."""
    deadline = time.monotonic() + timeout
    while True:
        value = check()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(interval)


def save_screenshot(path: Path, tab: str = "3D") -> Path:
    """Serve NOTEBOOK, open its ``tab`` page and write a PNG of the stage view to ``path``."""
    from playwright.sync_api import sync_playwright

    server = VoilaServer().start()
    try:
        with sync_playwright() as pw:
            browser = launch_browser(pw)
            try:
                page = Page(browser, server.url)
                page.select_tab(tab)
                canvas = page.stage().locator("canvas:visible").first
                wait_until(lambda: drawn_fraction(png_pixels(canvas.screenshot())) > 0.05, what="the 3D view")
                path.parent.mkdir(parents=True, exist_ok=True)
                page.stage().screenshot(path=str(path))
            finally:
                browser.close()
    finally:
        server.stop()
    return path


if __name__ == "__main__":
    reason = missing_requirements()
    if reason:
        sys.exit(reason)
    print(save_screenshot(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs/images/quickstart.png"))
