"""Open an HTML page in headless Chromium (Debian's chromium and chromium-driver, which
`make setup` installs) through Selenium, and read what a person would see; `snakemake --report`
pages get one check shared by every workflow test that builds one, in one browser per test
session (the `chromium` fixture of tests/conftest.py)."""

from __future__ import annotations

import shutil
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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

# Resolves to the number of table body rows each HTML data URI shows (-1 where it cannot be read).
TABLE_ROWS_JS = """
const done = arguments[arguments.length - 1];
const uris = arguments[0];
Promise.all(uris.map(uri => fetch(uri).then(response => response.text()).then(text =>
    new DOMParser().parseFromString(text, "text/html").querySelectorAll("tbody tr").length
).catch(() => -1))).then(done);
"""


@dataclass(frozen=True)
class RenderedReport:
    """What a Snakemake report shows in the browser: its results (path -> caption, data_uri,
    mime_type, ...), each image's decoded width, each HTML result's table rows, the page's text
    and the console's errors."""

    entries: dict[str, dict[str, Any]]
    image_widths: dict[str, int]
    table_rows: dict[str, int]
    page_text: str
    console_errors: list[dict[str, Any]]


def open_report(browser: webdriver.Chrome, html: Path) -> RenderedReport:
    """Load a `snakemake --report` page in `browser` and decode every result it holds."""
    browser.get_log("browser")  # drop what earlier pages logged
    browser.set_script_timeout(60)
    browser.get(html.as_uri())
    entries = browser.execute_script("return results;")
    images = [path for path, entry in entries.items() if entry["mime_type"].startswith("image/")]
    pages = [path for path, entry in entries.items() if entry["mime_type"] == "text/html"]
    widths = browser.execute_async_script(IMAGE_WIDTHS_JS, [entries[p]["data_uri"] for p in images])
    rows = browser.execute_async_script(TABLE_ROWS_JS, [entries[p]["data_uri"] for p in pages])
    page_text = browser.find_element("tag name", "body").text
    errors = [entry for entry in browser.get_log("browser") if entry["level"] == "SEVERE"]
    return RenderedReport(entries, dict(zip(images, widths)), dict(zip(pages, rows)), page_text,
                          errors)


def check_report(browser: webdriver.Chrome, html: Path, figures: Iterable[str]) -> RenderedReport:
    """Assert that the report holds every one of `figures` (paths relative to the working
    directory) with a caption, renders in `browser` (the session's `chromium` fixture) with no
    console error, and that each image decodes and each HTML table has rows; return what it
    shows for further checks."""
    figures = sorted(figures)
    assert figures, "the run wrote no figure to look for"
    report = open_report(browser, html)
    missing = [f for f in figures if f not in report.entries]
    assert not missing, f"figures not in the report: {missing}"
    uncaptioned = [f for f in figures if not report.entries[f]["caption"].strip()]
    assert not uncaptioned, f"figures without a caption: {uncaptioned}"
    assert not report.console_errors, report.console_errors
    assert all(width > 0 for width in report.image_widths.values()), report.image_widths
    assert all(rows > 0 for rows in report.table_rows.values()), report.table_rows
    shown = set(report.image_widths) | set(report.table_rows)
    assert set(figures) <= shown, f"figures neither image nor table: {set(figures) - shown}"
    return report
