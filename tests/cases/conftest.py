"""Fixtures shared by the case tests."""

import os

import pytest


@pytest.fixture(scope="module")
def flow_cache(tmp_path_factory):
    """One flow cache for a test module, for its process and the subprocesses it starts
    (``VALVEDEP_CACHE``; entries are keyed by the flow state, so sharing is safe and each
    flow is solved once). Returns the folder."""
    path = tmp_path_factory.mktemp("cache")
    old = os.environ.get("VALVEDEP_CACHE")
    os.environ["VALVEDEP_CACHE"] = str(path)
    yield path
    if old is None:
        os.environ.pop("VALVEDEP_CACHE")
    else:
        os.environ["VALVEDEP_CACHE"] = old
