"""Typed Zenoh configuration: the only place a ``zenoh.Config`` is built."""

from __future__ import annotations

import json
import socket
from typing import Literal

import zenoh
from pydantic import BaseModel, ConfigDict, Field


class BusConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    mode: Literal["peer", "client", "router"] = "peer"
    listen: list[str] = Field(default_factory=list, description="e.g. ['tcp/127.0.0.1:7447']")
    connect: list[str] = Field(default_factory=list)
    scouting: bool = Field(False, description="Multicast scouting; off so nothing leaves the host unasked.")

    def to_zenoh(self) -> zenoh.Config:
        cfg = zenoh.Config()
        cfg.insert_json5("mode", json.dumps(self.mode))
        cfg.insert_json5("listen/endpoints", json.dumps(self.listen))
        cfg.insert_json5("connect/endpoints", json.dumps(self.connect))
        cfg.insert_json5("scouting/multicast/enabled", json.dumps(self.scouting))
        if not self.scouting:
            cfg.insert_json5("scouting/gossip/enabled", "false")
        return cfg

    def open(self) -> zenoh.Session:
        return zenoh.open(self.to_zenoh())


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def loopback_pair() -> tuple[BusConfig, BusConfig]:
    """A listening and a connecting config on a free loopback port."""
    ep = f"tcp/127.0.0.1:{free_port()}"
    return BusConfig(listen=[ep]), BusConfig(connect=[ep])
