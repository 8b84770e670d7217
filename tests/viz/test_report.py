"""The HTML report: self-contained content, and rendered in a real headless Chromium."""

import os
import re
import shutil

import pytest
from toy_world import toy_episodes

from openfmnav.eval.runner import RunSpec, evaluate
from openfmnav.viz.report import write_report

CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@pytest.fixture
def two_runs(tmp_path):
    dirs = []
    for name, n in (("a", 4), ("b", 6)):
        evaluate(
            RunSpec(agent="toy", builder="toy_world:build"),
            toy_episodes(n),
            tmp_path / name,
            episodes_source=f"toy{n}",
            progress=False,
        )
        dirs.append(tmp_path / name)
    (dirs[0] / "videos").mkdir()
    (dirs[0] / "videos" / "toy-001.mp4").write_bytes(b"not really a video")
    return dirs


def test_report_is_self_contained_and_lists_failed_episodes_first(two_runs):
    path = write_report(two_runs)
    page = path.read_text()
    assert path == two_runs[0] / "report.html"
    assert "<script" not in page
    assert not re.search(r'(src|href)="(https?:)?//', page)  # nothing fetched from the network
    assert page.count('src="data:image/png;base64,') == 4 + 6
    assert 'id="summary"' in page and 'id="by-kind"' in page and 'id="failures"' in page
    assert "<svg" in page and "66.7 [" in page  # toy6 SR with its interval
    first_run = page.split("Episodes of")[1]
    rows = re.findall(r'<tr class="(fail|ok)"', first_run.split("</table>")[0])
    assert rows == sorted(rows, key=lambda c: c != "fail") and "fail" in rows and "ok" in rows
    assert 'href="videos/toy-001.mp4"' in page


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.mark.integration
def test_report_renders_in_headless_chromium(two_runs, tmp_path):
    required = os.environ.get("OPENFMNAV_REQUIRE_INTEGRATION") == "1"
    exe = _chromium()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    if exe is None or sync_playwright is None:
        why = "chromium not installed" if exe is None else "playwright not installed"
        if required:
            pytest.fail(f"OPENFMNAV_REQUIRE_INTEGRATION=1 but {why}")
        pytest.skip(f"{why} (pip install 'openfmnav[browser]'; apt-get install chromium)")
    path = write_report(two_runs)
    errors: list[str] = []
    requests: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("request", lambda r: requests.append(r.url))
        page.goto(path.as_uri())
        page.wait_for_load_state("load")
        assert page.locator("#summary tr").count() == 3  # header + two runs
        assert "toy (a)" in page.locator("#summary").inner_text()
        imgs = page.locator("img.thumb")
        assert imgs.count() == 10
        # Every thumbnail decoded and laid out (a broken image has naturalWidth 0).
        widths = page.eval_on_selector_all("img.thumb", "els => els.map(e => e.naturalWidth)")
        assert widths == [140] * 10
        box = page.locator("#kind-plot svg").bounding_box()
        assert box is not None and box["width"] > 300
        page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
        browser.close()
    assert not errors
    assert all(u.startswith(("file:", "data:")) for u in requests), requests
    assert (tmp_path / "report.png").stat().st_size > 10_000
