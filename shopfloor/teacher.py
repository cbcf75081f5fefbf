"""The SOP teacher: a model backend that answers as the plant's SOP program would.

It is plain automation, not a model: the dataset generator runs it on the twin to label
decision points, and evaluation reports it as the "SOP program" baseline. Plans come from
the caller (``plans``), since the SOP says nothing about planning.
"""

from __future__ import annotations

import json

from shopfloor.llm.backend import ModelReply, ModelRequest
from shopfloor.plant.loader import LoadedPlant
from shopfloor.sop import SopAnswer, SopProgram


class SopTeacher:
    name = "sop-program"

    def __init__(
        self, loaded: LoadedPlant, plans: dict[str, list[dict]] | None = None, default_plan: list[dict] | None = None
    ) -> None:
        self.loaded = loaded
        self.plans = dict(plans or {})
        self.default_plan = default_plan
        self._programs: dict[str, SopProgram] = {}
        #: The last answer per module, with its kind (sop / unexpected / idle).
        self.last: dict[str, SopAnswer] = {}

    def program(self, module_id: str) -> SopProgram:
        prog = self._programs.get(module_id)
        if prog is None:
            prog = self._programs[module_id] = SopProgram(self.loaded, module_id)
        return prog

    def complete(self, request: ModelRequest) -> ModelReply:
        if request.response == "call":
            answer = self.program(request.module_id).decide(request.events)
            self.last[request.module_id] = answer
            # No call (a step without `do:`, nothing recognised): the module's idle function,
            # whatever the plant names it; a module without one is a ValueError saying so.
            command = answer.call or self.loaded.plant.modules[request.module_id].idle_call()
            return ModelReply(json.dumps({"reason": answer.reason[:200], "command": command}), model=self.name)
        if request.response == "plan":
            order = request.extra.get("order", "")
            tasks = self.plans.get(order, self.default_plan)
            if tasks is None:
                raise RuntimeError(f"the SOP teacher has no plan for order {order!r}")
            return ModelReply(json.dumps({"reason": "given plan", "tasks": tasks}), model=self.name)
        return ModelReply("", model=self.name)
