"""The embedded model (no stand-in) makes a valid decision on the real twin."""

from __future__ import annotations

import pytest

from services.agent_runner.operator import OperatorAgent
from services.observer import Observer
from services.twin_mujoco import Twin, load_scenario
from shopfloor.bus.payloads import Clock
from shopfloor.llm.backends import backend_for

from .conftest import ROOT


@pytest.mark.slow
def test_embedded_model_decides_validly_on_the_twin(lab):
    pytest.importorskip("llama_cpp")
    sc = load_scenario(ROOT / "plants" / "scenarios" / "lab_inspection.yaml", plant=lab.plant)
    twin = Twin(lab, sc, seed=0)
    observer = Observer(lab)
    agent = OperatorAgent(lab, "inspection_operator", backend_for("local/gemma3-270m"))
    deadline = twin.now + 60
    while not agent.pending:
        agent.observe(observer.feed(twin.step(0.1), Clock(t=twin.now, mode="lockstep")))
        assert twin.now < deadline, "no triggering event within a minute of plant time"
    executed = []

    def execute(request):
        reply = twin.execute(request.call, request.module, request.request_id, request.agent)
        executed.append(reply)
        return reply

    out = agent.decide(execute)
    d = out.decision
    # The grammar makes every answer a valid call of this module; it reaches the twin unless
    # it is the explicit "nothing to do".
    assert d.valid, d.error
    assert d.call.split("(")[0] in lab.plant.modules["inspection_station"].function_map
    if d.call != "no_action()":
        assert executed and executed[0].accepted, executed
