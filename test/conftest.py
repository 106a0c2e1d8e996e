"""Test-session set-up: every test's tier, and one ROS domain of our own on localhost only.

Tiers (pure, node, process, lint; test/tiers.py): the collection hook below gives every test the
tier of its explicit mark or of the first matching rule of ``tiers.RULES``, and stops the session,
naming the test, when a test has no tier or two. ``pytest -m pure`` runs the pure tier alone.

The domain is claimed (flock) before any test creates a ROS entity and set in this process's
environment, which every subprocess the tests start inherits. Two suites on one machine therefore
never see each other, and nothing is announced on a network.

The built walking references are kept in a directory of the session's own
(``BRHL_CACHE_DIR``, :mod:`brhl_ros.sim.reference_cache`), inherited the same way: each suite
builds every reference it needs once, from its own code, and leaves nothing in the user's cache.
"""

from __future__ import annotations

import atexit
import gc
import os
import shutil
import tempfile

import pytest
from netns_testing import hosts  # noqa: F401 (the namespaces fixture, for every test)
from tiers import assign_tiers

from brhl_ros.errors import BagError
from brhl_ros.isolation import apply_isolation, claim_domain

#: pytester drives the nested sessions of test/test_tiers.py.
pytest_plugins = ("pytester",)

_CLAIM = claim_domain()
apply_isolation(_CLAIM.domain_id)
_CACHE = tempfile.mkdtemp(prefix="brhl-test-cache-")
os.environ["BRHL_CACHE_DIR"] = _CACHE
atexit.register(shutil.rmtree, _CACHE, True)


@pytest.hookimpl(tryfirst=True)  # before ``-m`` deselects by the marks given here
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Give every collected test its tier; refuse a test with none or two."""
    assign_tiers(items)


@pytest.fixture(scope="session")
def ros_domain_id() -> int:
    """Return the ROS domain this test session owns."""
    return _CLAIM.domain_id


@pytest.fixture
def rclpy_context():
    """Give the test an initialised rclpy context of its own, shut down after it."""
    import rclpy
    from rclpy.context import Context

    assert os.environ["ROS_DOMAIN_ID"] == str(_CLAIM.domain_id)
    context = Context()
    rclpy.init(context=context)
    yield context
    if context.ok():
        rclpy.shutdown(context=context)
    # a node left in a reference cycle keeps its DDS participant (and a latched topic such as
    # /plant/status) alive until the cycle is collected: collect it now, so that no later test of
    # the session discovers it
    gc.collect()


@pytest.fixture
def graph(rclpy_context):
    """Give the test an executor on its context and ``add(node)`` to spin a node in it.

    The nodes added are closed and destroyed after the test.
    """
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=rclpy_context)
    nodes = []

    def add(node):
        nodes.append(node)
        executor.add_node(node)
        return node

    yield rclpy_context, executor, add
    for node in nodes:
        if hasattr(node, "close"):
            try:
                node.close()
            except BagError:
                pass
        node.destroy_node()
