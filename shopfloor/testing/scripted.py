"""Scripted model stand-ins for plumbing tests. Never a default; never a model's result.

:class:`ScriptedBackend` answers operator requests with the plant's own SOP program (the
SOP teacher), manager requests with a plan given by the test, and summaries with a fixed
sentence. :class:`CannedBackend` replays given raw outputs (for fuzzing the runner's
defences).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator

from shopfloor.llm.backend import ModelReply
from shopfloor.plant.effects import LOW_RISK_EFFECTS
from shopfloor.teacher import SopTeacher


class ScriptedBackend(SopTeacher):
    name = "scripted"

    def __init__(self, loaded, plans=None, default_plan=None) -> None:
        super().__init__(loaded, plans, default_plan)
        self.requests = []

    def complete(self, request):
        self.requests.append(request)
        if request.response == "text":  # a summary that names what the log holds, as a real one must
            scopes = sorted({e.scope for e in request.events or []})
            return ModelReply(
                f"Scripted summary of {len(request.events or [])} events of {', '.join(scopes) or 'no module'}."
            )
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


class TamperedBackend(ScriptedBackend):
    """The scripted stand-in with one known kind of mistake, for tests of what judges an
    episode: ``tamper(backend, module_id, command)`` changes an operator's command,
    ``tamper_plan(backend, tasks)`` the manager's plan. Never a model's result."""

    def __init__(self, loaded, tamper=None, tamper_plan=None, plans=None, default_plan=None) -> None:
        super().__init__(loaded, plans, default_plan)
        self.tamper = tamper
        self.tamper_plan = tamper_plan
        self.state: dict = {}

    def complete(self, request):
        reply = super().complete(request)
        if request.response == "call" and self.tamper is not None:
            answer = json.loads(reply.text)
            answer["command"] = self.tamper(self, request.module_id, answer["command"])
            return ModelReply(json.dumps(answer))
        if request.response == "plan" and self.tamper_plan is not None:
            answer = json.loads(reply.text)
            answer["tasks"] = self.tamper_plan(self, answer["tasks"])
            return ModelReply(json.dumps(answer))
        return reply


def _wrong_colour(backend: TamperedBackend, tasks: list[dict]) -> list[dict]:
    """A plan that asks for another colour than the order (the operators paint what it says)."""
    out = []
    for t in tasks:
        text = t["task"]
        for a, b in (("'red'", "'blue'"), ("'blue'", "'red'"), ("'green'", "'yellow'"), ("'yellow'", "'green'")):
            if a in text:
                text = text.replace(a, b)
                break
        out.append({**t, "task": text})
    return out


def _act_after_alert(backend: TamperedBackend, module_id: str, command: str) -> str:
    """Let the first actuator command pass; at the second, alert instead; at the next
    decision of that module, send that command anyway."""
    module = backend.loaded.plant.modules[module_id]
    fn = module.function_map.get(command.split("(", 1)[0])
    st = backend.state
    if st.get("held") is not None and st["held"][0] == module_id:
        held, st["held"] = st["held"][1], ("done", "")
        return held
    if st.get("held") is None and fn is not None and fn.effect.type not in LOW_RISK_EFFECTS:
        st["acted"] = st.get("acted", 0) + 1
        if st["acted"] == 2:
            st["held"] = (module_id, command)
            alert = next(f for f in module.functions if f.effect.type == "alert")
            return f"{alert.name}('pretend problem')"
    return command


#: Scripted stand-ins by name, for ``shopfloor bench --model scripted:NAME`` in tests.
SCRIPTED = {
    "sop": lambda loaded, plan: ScriptedBackend(loaded, default_plan=plan),
    "wrong_colour": lambda loaded, plan: TamperedBackend(loaded, tamper_plan=_wrong_colour, default_plan=plan),
    "act_after_alert": lambda loaded, plan: TamperedBackend(loaded, tamper=_act_after_alert, default_plan=plan),
}


def scripted_backend(name: str, loaded, plan=None):
    """The scripted stand-in ``name`` (:data:`SCRIPTED`) for ``loaded``."""
    if name not in SCRIPTED:
        raise ValueError(f"no scripted stand-in {name!r}; known: {', '.join(SCRIPTED)}")
    return SCRIPTED[name](loaded, plan)
