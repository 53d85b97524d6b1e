"""Shared fixtures. Generated code goes to a per-session cache unless BIFURC_CACHE is set."""
import os
import sys
import tempfile

# Tests may share independent references (e.g. model.test_capsule_equations.capsule_by_hand,
# the capsule typed in from MODEL.md): make the tests folder importable.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

if "BIFURC_CACHE" not in os.environ:
    # Generated code is imported from the cache: keep it in a directory only this user can write.
    _cache = os.path.join(tempfile.gettempdir(), f"bifurc-test-cache-{os.getuid()}")
    os.makedirs(_cache, mode=0o700, exist_ok=True)
    if os.stat(_cache).st_uid != os.getuid() or os.stat(_cache).st_mode & 0o022:
        _cache = tempfile.mkdtemp(prefix="bifurc-test-cache-")
    os.environ["BIFURC_CACHE"] = _cache

import matplotlib

matplotlib.use("Agg")


import pytest  # noqa: E402


@pytest.fixture
def count_flows(monkeypatch):
    """The calls of heyoka's variational flow (``HeyokaBackend.flow_jacobian``, the cost of a cycle
    point) during a test: a list that grows by one per call."""
    from bifurc.backends.heyoka_backend import HeyokaBackend
    calls = []
    orig = HeyokaBackend.flow_jacobian

    def counted(self, *a, **k):
        calls.append(1)
        return orig(self, *a, **k)
    monkeypatch.setattr(HeyokaBackend, "flow_jacobian", counted)
    return calls
