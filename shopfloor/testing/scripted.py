"""Scripted model stand-ins for plumbing tests. Never a default; never a model's result.

:class:`ScriptedBackend` answers operator requests with the plant's own SOP program (the
SOP teacher), manager requests with a plan given by the test, and summaries with a fixed
sentence. :class:`CannedBackend` replays given raw outputs (for fuzzing the runner's
defences).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from shopfloor.llm.backend import ModelReply
from shopfloor.teacher import SopTeacher


class ScriptedBackend(SopTeacher):
    name = "scripted"

    def __init__(self, loaded, plans=None, default_plan=None) -> None:
        super().__init__(loaded, plans, default_plan)
        self.requests = []

    def complete(self, request):
        self.requests.append(request)
        if request.response == "text":
            return ModelReply("Scripted summary.")
        return super().complete(request)


class CannedBackend:
    """Replays ``outputs`` one per request, for fuzz tests of output handling."""

    name = "canned"

    def __init__(self, outputs: Iterable[str]) -> None:
        self._outputs: Iterator[str] = iter(outputs)
        self.calls = 0

    def complete(self, request):
        self.calls += 1
        return ModelReply(next(self._outputs))
