"""The offline Meshcat replay in headless Chromium, with the network off.

Needs Debian's chromium and chromium-driver (installed by .ci/run) and the
selenium package (a dev extra); skipped with a message where they are missing.
"""

import io
import shutil
import time

import numpy as np
import pytest

from fpm_drake.scenario import load_named_scenario
from fpm_drake.simulation import simulate

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    path = tmp_path_factory.mktemp("replay") / "replay.html"
    simulate(load_named_scenario("paper_gap_method_2"), mode="kinematic", duration=10.0,
             log_pmfs=False, html_path=path)
    return path


def test_replay_page_is_self_contained(replay):
    html = replay.read_text()
    assert "<script src=" not in html and "<link" not in html  # nothing to fetch
    assert 'fetch("data:application/octet-binary;base64,' in html  # the scene is inline


@pytest.fixture
def browser():
    if CHROMIUM is None or CHROMEDRIVER is None:
        pytest.skip("headless Chromium not installed (apt-get install chromium chromium-driver)")
    webdriver = pytest.importorskip("selenium.webdriver",
                                    reason="selenium not installed (pip install selenium)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--use-gl=swiftshader",
                     "--enable-unsafe-swiftshader", "--window-size=800,600", "--no-first-run",
                     "--disable-background-networking", "--disable-component-update",
                     "--disable-sync",
                     # The network off: every request goes to a dead proxy, even loopback.
                     "--proxy-server=127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
                     "--host-resolver-rules=MAP * ~NOTFOUND"):
        options.add_argument(argument)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


def screenshot(driver) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(driver.get_screenshot_as_png())).convert("RGB"),
                      dtype=float)


@pytest.mark.slow
def test_replay_renders_and_plays_offline(replay, browser):
    browser.get(replay.as_uri())
    deadline = time.time() + 20
    while time.time() < deadline and not browser.execute_script(
            "return typeof viewer !== 'undefined' && viewer.animator.duration > 0"):
        time.sleep(0.2)
    # Start the replay from the beginning, so a slow page load cannot have let
    # it run to its end already.
    browser.execute_script("viewer.animator.reset(); viewer.animator.play();")
    time.sleep(0.5)
    # The clock is read before each screenshot: software WebGL screenshots on a
    # loaded machine take seconds, and the 10 s replay may end meanwhile.
    t_first = browser.execute_script("return viewer.animator.time")
    playing = browser.execute_script("return viewer.animator.playing")
    first = screenshot(browser)
    time.sleep(1.0)
    t_second = browser.execute_script("return viewer.animator.time")
    second = screenshot(browser)
    # A non-blank canvas: many distinct colours, not one flat fill.
    assert first.std() > 10.0
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 100
    # The animation plays: its clock advances and the picture changes.
    assert playing is True
    assert t_second > t_first
    assert np.abs(second - first).mean() > 0.05
