"""Every Zenoh key expression Shopfloor uses. No key literal appears anywhere else.

Layout: ``sf/<plant>/<topic>/...``. Module and agent ids are the plant YAML's ids.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_SAFE = re.compile(r"^[A-Za-z0-9_\-]+$")


def _part(name: str) -> str:
    if not _SAFE.match(name):
        raise ValueError(f"{name!r} cannot be part of a key expression (letters, digits, _ and - only)")
    return name


@dataclass(frozen=True)
class Keys:
    plant: str
    prefix: str = "sf"

    @property
    def root(self) -> str:
        return f"{self.prefix}/{_part(self.plant)}"

    # Twin
    def state(self, module: str, component: str) -> str:
        """One component's state, published when it changes."""
        return f"{self.root}/state/{_part(module)}/{_part(component)}"

    @property
    def state_all(self) -> str:
        return f"{self.root}/state/**"

    @property
    def snapshot(self) -> str:
        """Periodic full snapshot of the twin."""
        return f"{self.root}/snapshot"

    @property
    def clock(self) -> str:
        return f"{self.root}/clock"

    @property
    def observations(self) -> str:
        """The twin's totally ordered stream of changes, outcomes and calls (for the observer)."""
        return f"{self.root}/twin/observations"

    def command(self, module: str) -> str:
        """Queryable that executes function calls on a module (the sender names itself)."""
        return f"{self.root}/cmd/{_part(module)}"

    def command_as(self, module: str, identity: str) -> str:
        """The same, sent as ``identity``: the key carries who sends, so a router's access
        control (by certificate) decides who may use it, and the gateway reads it from there."""
        return f"{self.root}/cmd/{_part(module)}/{_part(identity)}"

    def command_any(self, module: str) -> str:
        """What the twin's command queryable for a module listens on besides :meth:`command`."""
        return f"{self.root}/cmd/{_part(module)}/*"

    @property
    def approvals(self) -> str:
        """Queryable of the command gateway: ``ApprovalRequest`` (list, approve, reject, clear)
        → ``ApprovalReply``."""
        return f"{self.root}/gateway/approvals"

    @property
    def faults(self) -> str:
        """Put a fault injection here."""
        return f"{self.root}/faults"

    def lockstep(self, agent: str) -> str:
        """An agent's pending-decision flag (lockstep clock)."""
        return f"{self.root}/lockstep/{_part(agent)}"

    @property
    def lockstep_all(self) -> str:
        return f"{self.root}/lockstep/*"

    @property
    def lockstep_watermark(self) -> str:
        """The observer's progress (``ObserverWatermark``), published after every batch it handles."""
        return f"{self.root}/barrier/watermark"

    @property
    def lockstep_turn(self) -> str:
        """The twin grants one operator at a time its decision (``LockstepTurn``, lockstep clock)."""
        return f"{self.root}/barrier/turn"

    # Observer / event log
    @property
    def events(self) -> str:
        """The live global event log."""
        return f"{self.root}/events"

    @property
    def event_log(self) -> str:
        """Queryable: history since a sequence number, optionally for one agent."""
        return f"{self.root}/eventlog"

    # Agents
    def decisions(self, agent: str) -> str:
        return f"{self.root}/decisions/{_part(agent)}"

    @property
    def decisions_all(self) -> str:
        return f"{self.root}/decisions/*"

    def tasks(self, module: str) -> str:
        return f"{self.root}/tasks/{_part(module)}"

    @property
    def tasks_all(self) -> str:
        return f"{self.root}/tasks/*"

    @property
    def orders(self) -> str:
        return f"{self.root}/orders/new"

    @property
    def order_status(self) -> str:
        return f"{self.root}/orders/status"

    @property
    def summaries(self) -> str:
        return f"{self.root}/summaries"

    @property
    def summary_request(self) -> str:
        return f"{self.root}/summaries/request"

    # Liveliness
    def alive(self, service: str, name: str) -> str:
        return f"{self.root}/alive/{_part(service)}/{_part(name)}"

    def alive_of(self, service: str) -> str:
        """The liveliness tokens of every instance of one kind of service."""
        return f"{self.root}/alive/{_part(service)}/*"

    @property
    def alive_all(self) -> str:
        return f"{self.root}/alive/**"
