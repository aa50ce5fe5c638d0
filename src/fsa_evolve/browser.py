"""A real browser for tests, benches and the docs' pictures: Debian's chromium, headless,
driven by its chromedriver through Selenium, with a profile of its own and no network beyond
this machine; and ``wait_for``, the wait on a condition with a timeout that they all use."""

from __future__ import annotations

import shutil
import tempfile
import time
from contextlib import contextmanager
from typing import Any, Callable, Iterator

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1400,1000", "--enable-unsafe-swiftshader")


@contextmanager
def chromium() -> Iterator[Any]:
    """A headless Chromium (a Selenium WebDriver), quit at the end, its profile removed."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    if shutil.which(CHROMEDRIVER) is None or shutil.which(CHROMIUM) is None:
        raise RuntimeError("chromium and chromium-driver are not installed: 'make deps' installs them")
    profile = tempfile.mkdtemp(prefix="fsa-evolve-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (*FLAGS, f"--user-data-dir={profile}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    try:
        driver.set_page_load_timeout(60)
        driver.set_script_timeout(60)
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def wait_for(condition: Callable[[], Any], timeout: float, what: str) -> Any:
    """``condition()``'s first true value, checked every 0.05 s; AssertionError after ``timeout``."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
        time.sleep(0.05)


def severe_errors(driver: Any) -> list[str]:
    """The page's console errors (SEVERE) so far."""
    return [entry["message"] for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]
