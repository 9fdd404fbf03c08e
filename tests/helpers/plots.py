"""Figures in tests: closed after each test, lines found by their ``gid``."""
import pytest


@pytest.fixture
def close_figures():
    """Close every matplotlib figure after the test (use with
    ``pytestmark = pytest.mark.usefixtures("close_figures")``)."""
    yield
    import matplotlib.pyplot as plt
    plt.close("all")


def lines(ax, gid):
    """The lines of ``ax`` whose ``gid`` is ``gid``."""
    return [ln for ln in ax.get_lines() if ln.get_gid() == gid]
