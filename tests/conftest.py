"""Test configuration: reproducible hypothesis runs (CI must not draw new examples each run).

The Ctrl-C tests need Python's own SIGINT handler. A test run started in the
background of a non-interactive shell (``cmd &``) inherits an ignored SIGINT,
which every command it starts would inherit too, so the handler is restored
here, in each (xdist) test process.
"""

import signal

import pytest
from hypothesis import settings

settings.register_profile("repro", derandomize=True, print_blob=True)
settings.load_profile("repro")

if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session")
def example():
    """The paper's example instance (the shipped ``lib:paper-example``), read once."""
    from instances.io import read_instance
    from tests.paths import EXAMPLE

    return read_instance(EXAMPLE)
