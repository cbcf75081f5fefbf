"""Pytest fixtures (loaded with ``pytest_plugins = ["shopfloor.testing.fixtures"]``)."""

from __future__ import annotations

import pytest

from shopfloor.bus.config import BusConfig, loopback_pair


@pytest.fixture
def bus_configs() -> tuple[BusConfig, BusConfig]:
    """A listening and a connecting peer config on a free loopback port."""
    return loopback_pair()


@pytest.fixture
def zenoh_pair(bus_configs):
    """Two linked in-process Zenoh sessions (scouting off, tcp/127.0.0.1, free port)."""
    from shopfloor.testing.wait import wait_until

    listen_cfg, connect_cfg = bus_configs
    a = listen_cfg.open()
    try:
        b = connect_cfg.open()
        try:
            # Linked once each sees the other as a peer.
            wait_until(
                lambda: list(a.info.peers_zid()) and list(b.info.peers_zid()),
                timeout=10,
                message="the two Zenoh sessions to connect",
            )
            yield a, b
        finally:
            b.close()
    finally:
        a.close()


@pytest.fixture
def zenoh_session(bus_configs):
    """One in-process Zenoh session listening on a free loopback port."""
    s = bus_configs[0].open()
    try:
        yield s
    finally:
        s.close()
