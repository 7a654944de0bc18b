import pathlib

import numpy as np
import pytest

import taylorik as tk

DATA = pathlib.Path(__file__).resolve().parent.parent / "data"


@pytest.fixture(scope="session")
def planar5():
    return tk.load_robot("planar5")


@pytest.fixture(scope="session")
def puma560():
    return tk.load_robot("puma560")


@pytest.fixture(scope="session")
def features_urdf():
    return DATA / "features.urdf"


@pytest.fixture
def rng():
    return np.random.default_rng(2026)


# ---- a real browser: Debian's headless Chromium driven by Playwright ----------------------------

#: Software WebGL (SwiftShader) for the 3-D plots: a CI machine has no GPU, and recent
#: Chromium no longer falls back to it on its own. The page itself is composited in software:
#: through SwiftShader it cost the GPU process twice the CPU (4.5 s against 2.2 s for a run's
#: page and a failed run's, measured with psutil on a 2-core machine). One renderer for every
#: file:// tab (--process-per-site): a page whose plotly.min.js an open tab has loaded from the
#: same file does not compile it again, most of a page's load otherwise (benchmarks/README.md).
#: Source positions with the bytecode: Playwright's inspector session makes V8 record a detailed
#: stack trace for every Error created, and Plotly creates dozens while its script runs; with lazy
#: source positions each one re-parsed the bundle's huge top-level function (58 re-parses, 0.6 s
#: of a cold plotly.min.js's 1.2 s in a trace). No pipelines built when a WebGL program is linked
#: (ANGLE's warm-up): Plotly links programs, for picking, that a page's load never draws with;
#: the warm-up's threads in the GPU process took 0.22 CPU-s of a 3-D page's load (a trace), on
#: a 2-core machine beside the renderer's work. The browser tests' summed durations 5.27 -> 4.92 s
#: (medians of 5 alternated pairs, load average 1.2), most of it the first page's (2.52 -> 2.26 s).
CHROMIUM_ARGS = [
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-gpu-compositing",
    "--process-per-site",
    "--js-flags=--no-enable-lazy-source-positions",
    "--disable-angle-features=warmUpPipelineCacheAtLink",
]

#: The browser preferred: Debian's build of Chromium's headless shell (package
#: chromium-headless-shell, the same Chromium release as package chromium), the browser
#: Playwright itself runs headless. Full Chromium's headless mode runs the whole browser with
#: its window drawn off-screen: its browser process took 1.9 CPU-s against the shell's 0.35 s
#: for the tests' three pages, the GPU process 3.2 against 2.2 s, a launch 0.3 s against 0.1 s
#: (psutil, 2-core machine).
HEADLESS_SHELL = "chromium-headless-shell"


@pytest.fixture(scope="session")
def browser():
    """Headless Chromium from the system, never a downloaded one, launched once for the
    session: Debian's ``chromium-headless-shell`` (see HEADLESS_SHELL), else ``chromium``.
    Missing, the browser tests skip, unless TAYLORIK_REQUIRE_BROWSER=1 (scripts/test.sh sets
    it, as its set-up installs both): then they fail."""
    import os
    import shutil

    required = os.environ.get("TAYLORIK_REQUIRE_BROWSER") == "1"
    executable = shutil.which(HEADLESS_SHELL) or shutil.which("chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    if sync_playwright is None or executable is None:
        reason = "the browser tests need playwright (pip) and chromium-headless-shell or chromium (apt)"
        if required:
            pytest.fail(reason)
        pytest.skip(reason)
    with sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()


class OpenedPage:
    """A page opened from a file:// URL with the network blocked: ``page`` (Playwright's),
    ``problems`` (console errors, page errors and every request that is not for a file)."""

    def __init__(self, page, problems):
        self.page, self.problems = page, problems

    def figure(self, div_id: str, expression: str):
        """``expression`` evaluated with ``gd`` the Plotly graph div ``div_id``."""
        return self.page.evaluate(
            f"(() => {{ const gd = document.getElementById({div_id!r}); return {expression}; }})()"
        )

    def drawn_again(self) -> list:
        """The plots Plotly drew a second time at load, to widen margins too narrow for their
        labels (its automargin): the ids of their divs. A page draws each plot once."""
        return self.page.evaluate(
            "Array.from(document.querySelectorAll('.js-plotly-plot'))"
            ".filter((gd) => '_redrawFromAutoMarginCount' in gd._fullLayout).map((gd) => gd.id)"
        )

    def close(self):
        self.page.close()


@pytest.fixture(scope="session")
def open_page(browser):
    """``open_page(path)``: an OpenedPage, in a tab of its own, once every plot of the page is
    drawn. The tabs share one offline browser context; ``close()`` one when done with it."""
    context = browser.new_context(offline=True, viewport={"width": 1250, "height": 900})

    def opener(path):
        page = context.new_page()
        problems = []

        def route(r):
            if r.request.url.startswith("file:"):
                r.continue_()
            else:
                problems.append(f"network request: {r.request.url}")
                r.abort()

        page.route("**/*", route)
        page.on(
            "console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None
        )
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        page.goto(pathlib.Path(path).resolve().as_uri())
        page.wait_for_function('document.body.dataset.ready === "1"', timeout=30_000)
        return OpenedPage(page, problems)

    yield opener
    context.close()
