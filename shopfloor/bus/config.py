"""Typed Zenoh configuration: the only place a ``zenoh.Config`` is built."""

from __future__ import annotations

import json
import socket
from pathlib import Path
from typing import Literal

import zenoh
from pydantic import BaseModel, ConfigDict, Field


class BusConfig(BaseModel):
    """Mode, endpoints and scouting; or a Zenoh configuration file (``config_file``: TLS, mTLS,
    user/password, access control set the Zenoh way), which these fields then override only
    where given (``mode`` None, no endpoints: the file's). Multicast scouting stays off unless
    asked for: peers that scout find each other around a router's access control."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    mode: Literal["peer", "client", "router"] | None = Field(None, description="Default: the file's, else peer.")
    listen: list[str] = Field(default_factory=list, description="e.g. ['tcp/127.0.0.1:7447']")
    connect: list[str] = Field(default_factory=list)
    scouting: bool = Field(False, description="Multicast scouting; off so nothing leaves the host unasked.")
    config_file: Path | None = Field(None, description="A Zenoh JSON5 configuration file.")

    def to_zenoh(self) -> zenoh.Config:
        if self.config_file is not None:
            if not self.config_file.is_file():
                raise ValueError(f"{self.config_file}: no such Zenoh configuration file")
            cfg = zenoh.Config.from_file(str(self.config_file))
            if self.mode is not None:
                cfg.insert_json5("mode", json.dumps(self.mode))
            if self.listen:
                cfg.insert_json5("listen/endpoints", json.dumps(self.listen))
            if self.connect:
                cfg.insert_json5("connect/endpoints", json.dumps(self.connect))
        else:
            cfg = zenoh.Config()
            cfg.insert_json5("mode", json.dumps(self.mode or "peer"))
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
