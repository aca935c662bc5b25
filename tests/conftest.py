"""Fixtures shared by the finger tests: the default design and its sections, built once per module."""

import atexit
import os
import shutil
import tempfile

import pytest

from linkfinger.pipeline import cache
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.finger.sweep import model_sections

# the suite never reads the user's cache of continuum solutions (an entry from another checkout
# of the same code would hide a miss); within the session the solves it repeats are shared, as in
# a designer's runs; the CLI's subprocesses inherit it
os.environ[cache.DIR_ENV] = tempfile.mkdtemp(prefix="linkfinger-test-cache-")
atexit.register(shutil.rmtree, os.environ[cache.DIR_ENV], True)
os.environ.pop(cache.OFF_ENV, None)


@pytest.fixture(scope="module")
def config():
    return load_config()


@pytest.fixture(scope="module")
def sections(config):
    return model_sections(config)
