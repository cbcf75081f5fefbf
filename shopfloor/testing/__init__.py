"""Test helpers: in-process Zenoh sessions, waiting on conditions, scripted stand-ins.

Nothing here is used by production code paths; a scripted model is never a default.
"""

from shopfloor.testing.scripted import SCRIPTED, CannedBackend, ScriptedBackend, TamperedBackend, scripted_backend
from shopfloor.testing.wait import wait_until

__all__ = ["wait_until", "ScriptedBackend", "CannedBackend", "TamperedBackend", "SCRIPTED", "scripted_backend"]
