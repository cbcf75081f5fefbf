"""Talking to the command gateway over the bus from any host: pending approvals, decisions."""

from __future__ import annotations

from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import ApprovalReply, ApprovalRequest, decode, encode


class NoGateway(RuntimeError):
    """No twin (gateway) answered on the bus."""


def ask_gateway(session, keys: Keys, request: ApprovalRequest, timeout: float = 10.0) -> ApprovalReply:
    """Send ``request`` to the gateway's approvals queryable and return its reply."""
    for reply in session.get(keys.approvals, payload=encode(request), timeout=timeout):
        if reply.ok is not None:
            return decode(ApprovalReply, reply.ok.payload.to_bytes())
    raise NoGateway(f"no command gateway answered on {keys.approvals} within {timeout:g} s (is the twin up?)")
