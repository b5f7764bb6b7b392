"""The browser test's fixtures: a real `sphdrop serve` (the Python client tests' Server) and a
headless Chromium driven by Selenium (Debian's chromium, chromium-driver, python3-selenium)."""

import os
import pathlib
import sys
import tempfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "clients" / "python"))
sys.path.insert(0, str(ROOT / "clients" / "python" / "tests"))

from live_server import Server  # noqa: E402  (clients/python/tests/live_server.py)

ARTIFACTS = pathlib.Path(os.environ.get("SPHDROP_ARTIFACTS", ROOT / "build" / "artifacts" / "browser"))


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("serve"), extra=("--presets", str(ROOT / "examples")))
    yield s
    s.stop()


@pytest.fixture(scope="session")
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = os.environ.get("SPHDROP_CHROMIUM", "/usr/bin/chromium")
    profile = tempfile.mkdtemp(prefix="sphdrop-chromium-")
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--autoplay-policy=no-user-gesture-required", "--window-size=1280,1600",
                 "--user-data-dir=" + profile):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(os.environ.get("SPHDROP_CHROMEDRIVER", "/usr/bin/chromedriver")),
                              options=options)
    driver.set_page_load_timeout(30)
    yield driver
    driver.quit()


@pytest.fixture(scope="session")
def shots():
    ARTIFACTS.mkdir(parents=True, exist_ok=True)

    def save(driver, name):
        path = ARTIFACTS / (name + ".png")
        driver.save_screenshot(str(path))
        return path

    return save
