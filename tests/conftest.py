import os
import shutil
import tempfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

# The table cache (epd.tables, EPD_CACHE_DIR) of a test session lives in a temporary folder that the
# session removes: tests never read tables cached by another version of the code, and the user's
# ~/.cache/epd does not fill up with test tables. Set here, so every subprocess (CLI, Snakemake) inherits it.
_OWN_CACHE = "EPD_CACHE_DIR" not in os.environ
if _OWN_CACHE:
    os.environ["EPD_CACHE_DIR"] = tempfile.mkdtemp(prefix="epd-test-cache-")


def pytest_sessionfinish(session, exitstatus):
    if _OWN_CACHE:
        shutil.rmtree(os.environ["EPD_CACHE_DIR"], ignore_errors=True)


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO
