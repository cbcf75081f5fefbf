"""Scripted model stand-ins for plumbing tests. Never a default; never a model's result.

:class:`ScriptedBackend` answers operator requests with the plant's own SOP program
(:class:`shopfloor.sop.SopProgram`), manager requests with a plan given by the test, and
summaries with a fixed sentence. :class:`CannedBackend` replays given raw outputs (for
fuzzing the runner's defences).
"""
from __future__ import annotations

import json
from collections.abc import Iterable, Iterator

from shopfloor.plant.loader import LoadedPlant
from shopfloor.sop import SopProgram


class ScriptedBackend:
    name = "scripted"

    def __init__(self, loaded: LoadedPlant, plans: dict[str, list[dict]] | None = None,
                 default_plan: list[dict] | None = None) -> None:
        self.loaded = loaded
        self.plans = plans or {}
        self.default_plan = default_plan
        self._programs: dict[str, SopProgram] = {}
        self.requests = []

    def complete(self, request):
        from services.agent_runner.backend import ModelReply

        self.requests.append(request)
        if request.response == "call":
            prog = self._programs.get(request.module_id)
            if prog is None:
                prog = self._programs[request.module_id] = SopProgram(self.loaded, request.module_id)
            answer = prog.decide(request.events)
            command = answer.call or "no_action()"
            return ModelReply(json.dumps({"reason": answer.reason[:200], "command": command}))
        if request.response == "plan":
            order = request.extra.get("order", "")
            tasks = self.plans.get(order, self.default_plan)
            if tasks is None:
                raise RuntimeError(f"no scripted plan for order {order!r}")
            return ModelReply(json.dumps({"reason": "scripted plan", "tasks": tasks}))
        return ModelReply("Scripted summary.")


class CannedBackend:
    """Replays ``outputs`` one per request (cycling), for fuzz tests of output handling."""

    name = "canned"

    def __init__(self, outputs: Iterable[str]) -> None:
        self._outputs: Iterator[str] = iter(outputs)
        self.calls = 0

    def complete(self, request):
        from services.agent_runner.backend import ModelReply

        self.calls += 1
        return ModelReply(next(self._outputs))
