"""What every test of the package shares."""

import signal

import pytest


@pytest.fixture(autouse=True)
def _ctrl_c_raises_keyboard_interrupt():
    """The Ctrl-C tests interrupt the main thread as SIGINT would. A process started with
    SIGINT ignored (a background job of a non-interactive shell) never turns it into
    KeyboardInterrupt, so Python's own handler is put back for the test."""
    before = signal.getsignal(signal.SIGINT)
    if before is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    if before is signal.SIG_IGN:
        signal.signal(signal.SIGINT, before)
