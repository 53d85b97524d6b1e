"""The ``slow`` marker of the rotation tests (capsule staircases): select or skip them with -m."""


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a capsule staircase or tongue run (tens of seconds)")
