"""Open an HTML page in headless Chromium (Debian's chromium and chromium-driver, which
`make setup` installs) through Selenium, and read what a person would see."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager

from selenium import webdriver
from selenium.webdriver.chrome.service import Service


@contextmanager
def headless_chromium() -> Iterator[webdriver.Chrome]:
    """A headless Chromium whose console messages `driver.get_log("browser")` returns."""
    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium") or "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--window-size=1400,1000"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = Service(executable_path=shutil.which("chromedriver") or "/usr/bin/chromedriver")
    driver = webdriver.Chrome(service=service, options=options)
    try:
        yield driver
    finally:
        driver.quit()


# Resolves to the decoded width of each data URI (0 where the browser cannot decode it).
IMAGE_WIDTHS_JS = """
const done = arguments[arguments.length - 1];
const uris = arguments[0];
Promise.all(uris.map(uri => new Promise(resolve => {
    const image = new Image();
    image.onload = () => resolve(image.naturalWidth);
    image.onerror = () => resolve(0);
    image.src = uri;
}))).then(done);
"""
