"""llama.cpp's log is quiet unless asked for; long work reports progress (no model needed but
for the slow test, which loads the embedded model with an adapter)."""

from __future__ import annotations

import io
import os
import subprocess
import sys

import pytest

from shopfloor.llm import local
from shopfloor.llm.local import GGML_LOG_CONT, GGML_LOG_ERROR, GGML_LOG_WARN, LLAMA_LOG, LlamaLog, set_verbose
from shopfloor.progress import Progress, episode_progress

from .conftest import ROOT


def test_llama_log_shows_errors_only_unless_verbose():
    out = io.StringIO()
    log = LlamaLog(stream=out)
    log.write(2, "info\n")
    log.write(GGML_LOG_WARN, "lora for 'blk.0' cannot use buft 'CPU_REPACK', fallback to CPU\n")
    log.write(GGML_LOG_CONT, ".")  # continues the hidden warning: hidden too
    log.write(GGML_LOG_ERROR, "parse: error parsing grammar")
    log.write(GGML_LOG_CONT, " at line 3\n")  # continues the error: shown
    assert out.getvalue() == "parse: error parsing grammar at line 3\n"
    log.verbose = True
    log.write(GGML_LOG_WARN, "warn\n")
    log.write(1, "debug\n")
    assert out.getvalue().endswith("warn\ndebug\n")


def test_set_verbose_switches_the_process_log():
    before = LLAMA_LOG.verbose
    try:
        set_verbose(True)
        assert LLAMA_LOG.shows(GGML_LOG_WARN)
        set_verbose(False)
        assert not LLAMA_LOG.shows(GGML_LOG_WARN) and LLAMA_LOG.shows(GGML_LOG_ERROR)
    finally:
        set_verbose(before)


@pytest.mark.parametrize("value,verbose", [("1", True), ("true", True), ("0", False), ("", False)])
def test_shopfloor_verbose_env_turns_the_log_on(value, verbose):
    env = {**os.environ, "SHOPFLOOR_VERBOSE": value, "PYTHONPATH": str(ROOT)}
    out = subprocess.run(
        [sys.executable, "-c", "from shopfloor.llm.local import LLAMA_LOG; print(LLAMA_LOG.verbose)"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    assert out.stdout.strip() == str(verbose)


@pytest.mark.slow
def test_loading_a_model_with_an_adapter_prints_nothing_unless_verbose(capfd):
    """The adapter's load warnings (one per tensor) were a screenful at every `shopfloor eval`."""
    model = local.local_model("gemma3-270m+lab4")
    before = LLAMA_LOG.verbose
    try:
        set_verbose(False)
        model.unload()
        capfd.readouterr()
        assert model.llama is not None
        quiet = capfd.readouterr()
        assert "llama_adapter_lora_init_impl" not in quiet.err and "fallback to CPU" not in quiet.err, quiet.err[:500]
        set_verbose(True)
        model.unload()
        assert model.llama is not None
        loud = capfd.readouterr()
        assert "llama_adapter_lora_init_impl" in loud.err
    finally:
        set_verbose(before)
        model.unload()


def test_progress_on_a_terminal_redraws_one_line():
    out = io.StringIO()
    with Progress("eval m", 4, stream=out, tty=True, redraw_s=0) as bar:
        for i in range(1, 5):
            bar.update(i, f"strict {i / 4:.0%}")
    text = out.getvalue()
    assert text.count("\r") == 5 and text.endswith("\n") and text.count("\n") == 1
    last = text.rsplit("\r", 1)[1]
    assert "eval m [" + "#" * 24 + "] 4/4" in last and "strict 100%" in last


def test_progress_in_a_log_writes_lines_now_and_then_and_the_end():
    out = io.StringIO()
    bar = Progress("eval m", 100, stream=out, tty=False, every_s=3600)
    for i in range(1, 101):
        bar.update(i, f"strict {i}%")
    bar.close()
    bar.close()  # once only
    lines = out.getvalue().splitlines()
    assert len(lines) == 2 and "1/100" in lines[0] and "100/100" in lines[1] and "strict 100%" in lines[1]


def test_silent_progress_writes_nothing():
    out = io.StringIO()
    with Progress("x", 3, stream=out, enabled=False) as bar:
        bar.update(3, "done", force=True)
    assert out.getvalue() == ""


def test_episode_progress_says_at_once_who_is_deciding():
    out = io.StringIO()
    report = episode_progress(Progress("demo", 1800, unit=" s", stream=out, tty=False, every_s=3600))
    report("planning", 0.0, 0, None)
    report("step", 0.1, 0, None)  # plant steps: only every every_s
    report("deciding", 12.34, 3, "robot")
    lines = out.getvalue().splitlines()
    assert len(lines) == 2 and "planning the order" in lines[0]
    assert "12.3/1800 s" in lines[1] and "3 decisions; robot deciding" in lines[1]


def test_evaluate_reports_each_case_with_the_running_accuracy(lab):
    from shopfloor.dataset.evaluate import evaluate, sop_program_answerer

    from .test_dataset import _case

    out = io.StringIO()
    cases = [_case(1), _case(2, "conveyor_1_run('forward', 8)")]
    bar = Progress("eval sop-program", stream=out, tty=False, every_s=0)
    report = evaluate(lab, cases, sop_program_answerer(lab), "sop-program", "hand", progress=bar)
    lines = out.getvalue().splitlines()
    assert report["overall"]["strict"] == 0.5 and len(lines) == 2
    assert "1/2" in lines[0] and "strict 100.0%" in lines[0]
    assert "2/2" in lines[1] and "strict 50.0%" in lines[1]


def test_an_episode_reports_planning_each_decision_and_plant_time(lab, tmp_path):
    from services.twin_mujoco import load_scenario
    from shopfloor.orchestration.episode import Episode
    from shopfloor.testing import ScriptedBackend

    from .conftest import LAB_PLAN

    sc = load_scenario(ROOT / "plants" / "scenarios" / "lab_holder_fault.yaml", plant=lab.plant)
    backend = ScriptedBackend(lab, default_plan=LAB_PLAN)
    seen = []
    with Episode(
        lab,
        lambda model: backend,
        scenario=sc,
        seed=0,
        run_dir=tmp_path,
        record=False,
        on_progress=lambda *a: seen.append(a),
    ) as ep:
        result = ep.run(max_sim_s=600)
    assert seen[0] == ("planning", 0.0, 0, None)
    deciding = [s for s in seen if s[0] == "deciding"]
    assert len(deciding) == result.decisions and {s[3] for s in deciding} <= {a.agent_id for a in ep.agents}
    assert [s[2] for s in deciding] == list(range(result.decisions))  # decisions made before each one
    steps = [s[1] for s in seen if s[0] == "step"]
    assert steps == sorted(steps) and steps[-1] == pytest.approx(result.sim_seconds, abs=0.11)
