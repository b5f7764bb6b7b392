"""Fixtures of the client tests: a real `sphdrop serve` (live_server.py), plain and with tokens."""

import pathlib
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the client from the source tree
sys.path.insert(0, str(HERE))

from live_server import Server, tiny_run  # noqa: E402,F401  (tiny_run: for the tests)


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("serve"))
    yield s
    s.stop()


@pytest.fixture(scope="session")
def token_server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("serve-token"), token="s3cret-token-for-tests")
    yield s
    s.stop()
