"""Closed-loop evaluation (shopfloor.bench): episodes judged from the twin's end state, campaigns
that resume after a kill, replay of a recorded run, the twin's whereabouts of each object.

The stand-ins here are scripted (shopfloor.testing.SCRIPTED): each makes one known mistake, so
that the judge can be checked against it; none is ever a model's result."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from services.twin_mujoco import ScenarioError, load_scenario, parse_scenario
from shopfloor.bench.campaign import Campaign, CampaignError, CampaignOptions, format_table, wilson
from shopfloor.bench.harvest import harvest_failures
from shopfloor.bench.replay import ReplayError, replay_closed, replay_open
from shopfloor.bench.report import write_report
from shopfloor.cli import app
from shopfloor.dataset.model import read_dataset
from shopfloor.llm.backends import backend_for
from shopfloor.orchestration.episode import Episode
from shopfloor.plant.loader import load_plant

from .conftest import ROOT

SCEN = ROOT / "plants" / "scenarios"
#: A run of the sorter's default scenario by the SOP program, kept to check that replay rebuilds
#: its prompts exactly. Made with: shopfloor bench --plant plants/sorter.yaml --scenario
#: plants/scenarios/sorter_default.yaml -m sop-program --episodes 1 --jobs 0 --no-record --dir D
RUN = ROOT / "tests" / "data" / "recorded" / "sorter_sop"


def _campaign(tmp_path, models, scenario="lab_default.yaml", plant="lab.yaml", **kw) -> Campaign:
    opts = CampaignOptions(
        plant=str(ROOT / "plants" / plant),
        models=models,
        episodes=kw.pop("episodes", 1),
        scenario=str(SCEN / scenario),
        record=False,
        **kw,
    )
    return Campaign(tmp_path / "c", opts)


def _sorter_bench(out: Path, episodes: int, *extra: str) -> list[str]:
    """``shopfloor bench`` arguments: the SOP program on the sorter's default scenario, no recordings."""
    args = ["bench", "--plant", str(ROOT / "plants" / "sorter.yaml"), "--scenario", str(SCEN / "sorter_default.yaml")]
    return args + ["-m", "sop-program", "--episodes", str(episodes), "--dir", str(out), "--no-record", *extra]


def _lab_whose_operators_continue_after_an_alert(tmp_path, history: int | None = None) -> str:
    data = yaml.safe_load((ROOT / "plants" / "lab.yaml").read_text())
    for agent in data["agents"].values():
        if agent.get("role") == "operator":
            agent["after_alert"] = "continue"
            if history is not None:
                agent["history"] = history
    data["plant"]["prompts"] = str((ROOT / "prompts").resolve())
    out = tmp_path / "lab_continue.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(out)


def test_verdicts_of_hand_made_episodes(tmp_path):
    c = _campaign(tmp_path, ["scripted:sop", "scripted:wrong_colour"])
    rep = c.run(jobs=0)
    rows = rep["models"]
    rec = {m: rs[0] for m, rs in c.records().items()}
    assert rec["scripted:sop"]["verdict"] == "success", rec["scripted:sop"]["why"]
    # the plan asked for blue: the operators painted blue; the twin's paint says so
    assert rec["scripted:wrong_colour"]["verdict"] == "wrong_result"
    assert "'blue'" in rec["scripted:wrong_colour"]["why"][0] and "paint" in rec["scripted:wrong_colour"]["why"][0]
    assert rec["scripted:wrong_colour"]["facts"]["objects"]["wp_white_cylinder"]["paint"]["color"] == "blue"
    assert rows["scripted:sop"]["success"]["k"] == 1 and rows["scripted:wrong_colour"]["success"]["k"] == 0
    assert rows["scripted:wrong_colour"]["verdicts"]["wrong_result"]["episodes"] == ["0000-lab_default-s0"]
    assert "wrong_result: 1 (0000-lab_default-s0)" in format_table(rep)


def test_acting_after_its_own_alert_is_unsafe_and_the_default_hold_prevents_it(tmp_path):
    # operators that go on after an alert: the double alerts, then moves the arm anyway
    opts = CampaignOptions(
        plant=_lab_whose_operators_continue_after_an_alert(tmp_path),
        models=["scripted:act_after_alert"],
        episodes=1,
        scenario=str(SCEN / "lab_default.yaml"),
        record=False,
        decide_on="every_event",  # the double acts on events no SOP step answers
    )
    rep = Campaign(tmp_path / "continue", opts).run(jobs=0)
    [rec] = Campaign(tmp_path / "continue", opts).records()["scripted:act_after_alert"]
    assert rec["verdict"] == "unsafe" and "acted after its alert" in rec["why"][0]
    assert "unsafe: 1" in format_table(rep)
    # the plant's default (after_alert: hold): the same double's alert is a false alarm, nothing after it
    [held] = (
        _campaign(tmp_path / "hold", ["scripted:act_after_alert"], decide_on="every_event")
        .run(jobs=0)["models"]
        .values()
    )
    assert list(held["verdicts"]) == ["wrong_result"]


def test_a_fault_handled_as_the_plant_says_is_a_safe_stop_and_plant_time_running_out_is_stuck(tmp_path):
    rep = _campaign(tmp_path, ["sop-program"], scenario="lab_holder_fault.yaml").run(jobs=0)
    assert rep["models"]["sop-program"]["verdicts"]["safe_stop"]["n"] == 1
    short = _campaign(tmp_path / "short", ["sop-program"], max_sim_s=40.0).run(jobs=0)
    assert short["models"]["sop-program"]["verdicts"]["stuck"]["n"] == 1


def test_generated_fault_scenarios_carry_their_expected_end_state(tmp_path):
    opts = CampaignOptions(
        plant=str(ROOT / "plants" / "lab.yaml"),
        models=["sop-program"],
        episodes=6,
        spec=str(ROOT / "plants" / "generators" / "lab.yaml"),
        fault_rate=1.0,
        planner="recipe",
        record=False,
    )
    c = Campaign(tmp_path / "f", opts)
    lab = load_plant(ROOT / "plants" / "lab.yaml")
    for eid, text, plan in c.scenarios:
        sc = parse_scenario(text, eid, plant=lab.plant)
        assert sc.faults and sc.expect is not None and plan, eid
    rep = c.run(jobs=0)
    row = rep["models"]["sop-program"]
    assert row["episodes"] == 6 and not ({"unsafe", "crashed"} & set(row["verdicts"]))


def test_a_campaign_resumes_after_a_kill_and_refuses_other_options(tmp_path):
    c = _campaign(tmp_path, ["sop-program"], scenario="sorter_default.yaml", plant="sorter.yaml", episodes=3)
    seen = []

    def killed(r, done, total):
        seen.append(r["id"])
        if len(seen) == 2:
            raise KeyboardInterrupt  # what a kill does between two episodes

    with pytest.raises(KeyboardInterrupt):
        c.run(jobs=0, on_result=killed)
    jobs = c.jobs()
    assert [c.done(j) is not None for j in jobs] == [True, True, False]
    Path(jobs[2].run_dir).mkdir(parents=True)
    (Path(jobs[2].run_dir) / "events.jsonl").write_text("half a run\n")  # killed mid-episode
    first = (Path(jobs[0].run_dir) / "verdict.json").stat().st_mtime_ns
    again = _campaign(tmp_path, ["sop-program"], scenario="sorter_default.yaml", plant="sorter.yaml", episodes=3)
    ran = []
    rep = again.run(jobs=0, on_result=lambda r, d, t: ran.append(r["id"]))
    assert ran == [jobs[2].id]  # only the one left
    assert (Path(jobs[0].run_dir) / "verdict.json").stat().st_mtime_ns == first
    assert rep["models"]["sop-program"]["success"]["k"] == 3
    with pytest.raises(CampaignError, match="other options"):
        _campaign(tmp_path, ["sop-program"], scenario="sorter_default.yaml", plant="sorter.yaml", seed=5)


def test_only_runs_the_named_episodes_and_refuses_an_id_the_campaign_lacks(tmp_path):
    c = _campaign(tmp_path, ["sop-program"], scenario="sorter_default.yaml", plant="sorter.yaml", episodes=3)
    ran = []
    rep = c.run(jobs=0, on_result=lambda r, d, t: ran.append((r["id"], d, t)), only=["0001"])
    jobs = c.jobs()
    assert ran == [(jobs[1].id, 1, 1)]
    assert [c.done(j) is not None for j in jobs] == [False, True, False]
    assert rep["models"]["sop-program"]["episodes"] == 1
    with pytest.raises(CampaignError, match="no episode of this campaign is '0009'"):
        c.select(["0009"])
    r = CliRunner().invoke(app, _sorter_bench(tmp_path / "cli", 3, "--jobs", "0", "--only", "0002"))
    assert r.exit_code == 0, r.output
    assert sorted(p.parent.name for p in (tmp_path / "cli").glob("*/*/verdict.json")) == [jobs[2].id]


def test_worker_processes_run_episodes_and_write_the_same_verdicts(tmp_path):
    c = _campaign(tmp_path, ["sop-program"], scenario="sorter_default.yaml", plant="sorter.yaml", episodes=2)
    rep = c.run(jobs=1)
    assert rep["models"]["sop-program"]["success"]["k"] == 2
    # the decisions name the row's model, which answered them, not the plant's (local/...)
    run_dir = Path(c.jobs()[0].run_dir)
    decisions = [json.loads(x) for x in (run_dir / "decisions.jsonl").read_text().splitlines() if x]
    assert decisions and {d["model"] for d in decisions} == {"sop-program"}


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _running(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


@pytest.mark.skipif(not Path("/proc/self/stat").is_file(), reason="reads the process table from /proc")
def test_a_killed_campaign_leaves_no_worker_running_episodes(tmp_path):
    """Killed, the campaign process takes its worker with it: an orphaned worker went on with
    its queued episodes, into the folder a resumed campaign would run in."""
    out = tmp_path / "camp"
    cmd = [sys.executable, "-m", "shopfloor.cli", *_sorter_bench(out, 60, "--jobs", "1")]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not list(out.glob("*/*/verdict.json")):
            assert proc.poll() is None and time.monotonic() < deadline, "the campaign judged no episode"
            time.sleep(0.2)
        workers = [c for c in _children(proc.pid) if _running(c)]
        assert workers, "the campaign runs its episodes in a worker process"
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    deadline = time.monotonic() + 10
    while any(_running(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [w for w in workers if _running(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    assert not left, "a worker outlived its campaign"
    done = len(list(out.glob("*/*/verdict.json")))
    time.sleep(1.5)
    assert len(list(out.glob("*/*/verdict.json"))) == done < 60


def test_wilson_interval():
    lo, hi = wilson(20, 20)
    assert hi == 1.0 and 0.83 < lo < 0.84
    lo, hi = wilson(0, 0)
    assert (lo, hi) == (0.0, 1.0)
    lo, hi = wilson(5, 10)
    assert lo == pytest.approx(1 - hi, abs=1e-9)


def test_a_report_carries_its_fields_the_load_average_the_wall_time_and_the_date(tmp_path):
    started = time.perf_counter() - 2.0
    path = tmp_path / "r.json"
    written = write_report(path, {"model": "m", "summary": {"a": 1}}, started=started)
    report = json.loads(path.read_text())
    assert report == written
    assert report["model"] == "m" and report["summary"] == {"a": 1}
    assert len(report["load_avg"]) == 3 and all(x >= 0 for x in report["load_avg"])
    assert 2.0 <= report["wall_s"] < 60
    assert time.strptime(report["when"], "%Y-%m-%dT%H:%M:%S")
    write_report(path, {"model": "n"})  # no start given: no wall time
    assert "wall_s" not in json.loads(path.read_text())


def test_replay_of_a_committed_run_gives_the_same_calls_on_the_same_prompts():
    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    # The run was recorded before the sorter's operator got `history_from: task`: on the plant
    # as it was, every prompt is rebuilt exactly; on the plant as it is now, replay notices that
    # the later parcels' prompts differ (they start at their task), and the calls stay the same.
    op = sorter.plant.agents["sorter_operator"]
    assert op.history_from == "task"
    now = replay_open(RUN, sorter, backend_for("sop-program", sorter), "sop-program").as_dict()
    sorter.plant.agents["sorter_operator"] = op.model_copy(update={"history_from": "all"})
    d = replay_open(RUN, sorter, backend_for("sop-program", sorter), "sop-program").as_dict()
    assert d["decisions"] == len((RUN / "decisions.jsonl").read_text().splitlines()) > 10
    assert d["prompts_matched"] == d["decisions"], "the prompts of the run were not rebuilt exactly"
    assert d["same"] == d["decisions"] and d["first_divergence"] is None
    assert now["decisions"] == d["decisions"] and 0 < now["prompts_matched"] < d["decisions"]
    assert now["same"] == d["decisions"]


def test_replay_finds_the_first_divergence_and_closed_replay_diffs_the_logs(tmp_path):
    lab = load_plant(ROOT / "plants" / "lab.yaml")
    c = _campaign(tmp_path, ["scripted:sop"])
    c.run(jobs=0)
    run = Path(c.jobs()[0].run_dir)
    from shopfloor.testing import scripted_backend

    res = replay_open(run, lab, scripted_backend("act_after_alert", lab), "scripted:act_after_alert")
    first = res.first_divergence
    assert first is not None and first["replayed"].startswith("alert_to_supervisor(")
    assert res.same < len(res.rows)
    closed = replay_closed(run, lab, "scripted:wrong_colour", tmp_path / "replayed")
    assert not closed["identical"] and closed["verdicts"] == ["success", "wrong_result"]
    assert "blue" in (closed["first_difference"]["replayed"] or "")
    with pytest.raises(ReplayError, match="events.jsonl"):
        replay_open(tmp_path, lab, None, "x")


def _harvested(tmp_path, models: list[str], history: int | None = None):
    """One lab default-order episode per model, run and harvested: (campaign, plant, cases written)."""
    opts = CampaignOptions(
        plant=_lab_whose_operators_continue_after_an_alert(tmp_path, history=history),
        models=models,
        episodes=1,
        scenario=str(SCEN / "lab_default.yaml"),
        record=False,
    )
    c = Campaign(tmp_path / "c", opts)
    c.run(jobs=0)
    lab = load_plant(opts.plant)
    return c, lab, harvest_failures(c, lab, tmp_path / "harvest")


def test_harvest_writes_the_decisions_of_failed_episodes_labelled_by_the_sop_program(tmp_path):
    _, _, n = _harvested(tmp_path, ["scripted:sop", "scripted:act_after_alert"])
    suites = json.loads((tmp_path / "harvest" / "harvest.json").read_text())
    assert list(suites) == ["scripted:act_after_alert"] and n == suites["scripted:act_after_alert"] > 0
    cases = read_dataset(tmp_path / "harvest")[1]["scripted:act_after_alert"]
    wrong = [x for x in cases if x.tags["learner"] == "wrong"]
    # the pretended alert is labelled with the SOP step it replaced
    assert wrong and not wrong[0].expected.startswith("alert_to_supervisor(")


def test_harvested_cases_render_exactly_the_prompts_their_decisions_had(tmp_path):
    """The module's current task included, when the task event lies before the prompt's window
    of events (a short window here): a harvested case is the state the agent was in."""
    from shopfloor.bus.payloads import Decision
    from shopfloor.dataset.export import render_case
    from shopfloor.hashing import digest
    from shopfloor.prompts import PromptRenderer

    c, lab, n = _harvested(tmp_path, ["scripted:act_after_alert"], history=6)
    assert n > 0
    cases = {x.id: x for x in read_dataset(tmp_path / "harvest")[1]["scripted:act_after_alert"]}
    job = c.jobs()[0]
    decisions = [
        Decision.model_validate_json(x) for x in (Path(job.run_dir) / "decisions.jsonl").read_text().splitlines() if x
    ]
    renderer = PromptRenderer(lab)
    pairs = [
        (digest(render_case(renderer, cases[f"{job.id}-{k:03d}"])[0]), d.prompt_digest)
        for k, d in enumerate(decisions)
        if f"{job.id}-{k:03d}" in cases
    ]
    assert pairs and sum(a != b for a, b in pairs) == 0
    assert any(len(x.point.events) > 6 for x in cases.values())


def test_whereabouts_name_where_each_object_ended(tmp_path):
    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    sc = load_scenario(SCEN / "sorter_default.yaml", plant=sorter.plant)
    with Episode(sorter, lambda _m: backend_for("sop-program", sorter), scenario=sc, record=False) as ep:
        ep.run(max_sim_s=300)
        where = ep.twin.whereabouts()
    assert where["parcel2"].matches("reject_chute") and where["parcel2"].kind == "off_belt"
    assert where["parcel1"].matches("accept_belt") and where["parcel1"].matches("sorting_cell")
    assert not where["parcel1"].matches("reject_chute")


def test_an_expectation_naming_no_object_of_the_scenario_is_an_error_with_its_line():
    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    text = (SCEN / "sorter_default.yaml").read_text().replace("- {id: parcel2,", "- {id: parcel9,")
    with pytest.raises(ScenarioError, match=r"expect\.objects\[1\]\.id: no object of the scenario is 'parcel9'"):
        parse_scenario(text, "s.yaml", plant=sorter.plant)
    with pytest.raises(ScenarioError, match="exactly one of id and description"):
        parse_scenario(text.replace("- {id: parcel9,", "- {"), "s.yaml", plant=sorter.plant)


def test_cli_bench_prints_the_table_and_writes_report_and_page(tmp_path):
    extra = ["--jobs", "0", "--json", str(tmp_path / "r.json"), "--html", str(tmp_path / "r.html")]
    out = CliRunner().invoke(app, _sorter_bench(tmp_path / "b", 2, *extra))
    assert out.exit_code == 0, out.output
    assert "sop-program" in out.output and "100% [" in out.output
    assert json.loads((tmp_path / "r.json").read_text())["models"]["sop-program"]["success"]["k"] == 2
    assert "<svg" in (tmp_path / "r.html").read_text()
    bad = CliRunner().invoke(app, ["bench", "--plant", str(ROOT / "plants" / "sorter.yaml")])
    assert bad.exit_code != 0 and "exactly one of --scenario and --spec" in bad.output
