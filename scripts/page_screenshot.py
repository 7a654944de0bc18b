"""The README's screenshot of a run's page, taken by the headless Chromium the tests use.

    .venv/bin/python scripts/page_screenshot.py [docs/images/run-page.png]

Plans Fig. 4's run (PUMA560, astroid, Taylor, σ = 0.01 s, h = 0.2), writes its page into a
temporary folder, moves the slider to mid-run and photographs the top of the page.
"""

import pathlib
import shutil
import sys
import tempfile

from playwright.sync_api import sync_playwright

from taylorik.paper import experiments

# as tests/python/conftest.py: software WebGL, no GPU needed
CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def main(out: str = "docs/images/run-page.png") -> None:
    setup = experiments.figures()["fig4"]
    res = setup.run()
    with tempfile.TemporaryDirectory() as folder:
        page_file = pathlib.Path(folder) / "fig4.html"
        res.to_html(page_file, setup.robot, title="Fig. 4: PUMA560, Taylor (Eq. 8), σ = 0.01 s, h = 0.2")
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=CHROMIUM_ARGS)
            page = browser.new_context(offline=True, viewport={"width": 1100, "height": 1250}).new_page()
            page.goto(page_file.as_uri())
            page.wait_for_function('document.body.dataset.ready === "1"', timeout=60_000)
            rail = page.locator("#frame").bounding_box()
            page.mouse.click(rail["x"] + 0.45 * rail["width"], rail["y"] + rail["height"] / 2)
            page.wait_for_function(
                "document.body.dataset.frame !== '0' && "
                "DATA.frame_times[Number(document.body.dataset.frame)] === "
                "Number(document.body.dataset.cursor)"
            )
            page.evaluate("window.scrollTo(0, 0)")
            page.screenshot(path=out)
            browser.close()
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
