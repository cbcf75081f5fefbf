"""The Zenoh bus: key expressions, typed config, payloads, the service base class."""

from shopfloor.bus.config import BusConfig, free_port, loopback_pair
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import PayloadError, decode, encode
from shopfloor.bus.service import RELIABLE, Service

__all__ = ["BusConfig", "free_port", "loopback_pair", "Keys", "PayloadError", "decode", "encode", "RELIABLE", "Service"]
