"""Fixtures for PyBullet tests: a headless (DIRECT) physics client per test."""

from __future__ import annotations

import pybullet
import pytest


@pytest.fixture
def bullet():
    """(pybullet module, client id) of a fresh DIRECT client, disconnected after the test."""
    cid = pybullet.connect(pybullet.DIRECT)
    yield pybullet, cid
    pybullet.disconnect(cid)
