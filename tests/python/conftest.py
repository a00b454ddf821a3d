"""What several test files need, and fail without: a missing binary, namespace support or Dask
is a broken test environment (``make test`` provides all three), never a reason to skip."""

import os
import subprocess

import pytest

from ttbot import netns, paths


@pytest.fixture(scope="session", autouse=True)
def signing_key(tmp_path_factory):
    """The tests' own key (ttbot.auth), never the user's: named in $TTBOT_KEY_FILE, so ttbot-rt,
    the in-process System and every sender started by a test sign and verify with it."""
    from ttbot import auth

    path = auth.init_key(tmp_path_factory.mktemp("key") / "key")
    old = os.environ.get(auth.KEY_ENV)
    os.environ[auth.KEY_ENV] = str(path)
    yield path
    if old is None:
        os.environ.pop(auth.KEY_ENV, None)
    else:
        os.environ[auth.KEY_ENV] = old


@pytest.fixture(scope="session")
def rt():
    """The ttbot-rt binary, taking its documented command line."""
    found = paths.find_ttbot_rt()
    if found is None:
        pytest.fail("ttbot-rt is not built (ttbot.paths.find_ttbot_rt() found none; build it or set $TTBOT_RT)")
    usage = subprocess.run([str(found), "--help"], capture_output=True, text=True, timeout=10)
    if "--lcm-url" not in usage.stdout + usage.stderr:
        pytest.fail(f"{found} does not take its command line (--help does not list --lcm-url)")
    return found


@pytest.fixture(scope="session")
def netns_required():
    """Network namespaces (root or CAP_NET_ADMIN, and iproute2): LCM multicast runs only inside one."""
    if not netns.available():
        pytest.fail(f"network namespaces unavailable: {netns.unavailable_reason()} (run the tests as root)")


@pytest.fixture(scope="session")
def dask_scheduler():
    """The address of an in-process Dask cluster of two worker processes (one thread each, as a
    simulator run is one thread)."""
    try:
        from dask.distributed import LocalCluster
    except ImportError as e:
        pytest.fail(f"dask.distributed is not installed ({e}); the Makefile's PY_PACKAGES install it")

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        yield cluster.scheduler_address
