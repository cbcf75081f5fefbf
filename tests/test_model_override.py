"""`--model M` overrides every agent's model: the backend answers with its own model, and
`sop-program` is the plant's SOP program, never the base LLM."""

from __future__ import annotations

import functools
import subprocess
import sys
from pathlib import Path

import pytest

from shopfloor.llm.backend import ModelRequest
from shopfloor.llm.backends import LlmBackend, backend_for
from shopfloor.orchestration.episode import Episode
from shopfloor.plant.models import Decoding
from shopfloor.teacher import SopTeacher

ROOT = Path(__file__).resolve().parent.parent


def test_a_backend_asks_its_own_model_not_the_one_the_request_names():
    request = ModelRequest(model="local/gemma3-270m", prefix="p", rest="r", functions=None, decoding=Decoding())
    with pytest.raises(Exception, match="unknown local model .no-such-model."):  # before any model loads
        LlmBackend("local/no-such-model").complete(request)


def test_sop_program_overrides_every_agent(lab):
    with Episode(lab, functools.partial(backend_for, loaded=lab), model="sop-program", record=False) as ep:
        backends = [a.backend for a in ep.agents] + [ep.manager.backend, ep.summarizer.backend]
        assert backends and all(isinstance(b, SopTeacher) for b in backends)


def test_sop_program_needs_the_plant():
    with pytest.raises(ValueError, match="backend_for\\('sop-program', loaded\\)"):
        backend_for("sop-program")


def test_demo_with_sop_program_does_not_load_llama(tmp_path):
    code = (
        "import sys, functools\n"
        "from shopfloor.plant.loader import load_plant\n"
        "from shopfloor.llm.backends import backend_for\n"
        "from shopfloor.orchestration.episode import Episode\n"
        "from services.twin_mujoco import load_scenario\n"
        "lp = load_plant('plants/sorter.yaml')\n"
        "sc = load_scenario('plants/scenarios/sorter_default.yaml', plant=lp.plant)\n"
        "with Episode(lp, functools.partial(backend_for, loaded=lp), scenario=sc, model='sop-program', "
        "record=False) as ep:\n"
        "    ep.run(None, max_sim_s=60)\n"
        "print('llama loaded' if any(m.startswith('llama_cpp') for m in sys.modules) else 'no llama')\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        env={**__import__("os").environ, "PYTHONPATH": str(ROOT)},
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().splitlines()[-1] == "no llama"
