"""``shopfloor bench``: closed-loop campaigns judged by what physically happened
(:mod:`shopfloor.bench`)."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from shopfloor.cli.base import app
from shopfloor.cli.common import fail, load_or_exit


@app.command("bench")
def bench(
    plant: Path = typer.Option(..., "--plant", help="The plant file."),
    scenario: Path | None = typer.Option(None, help="A scenario file with `expect:` (each episode another seed)."),
    spec: Path | None = typer.Option(None, help="A generator spec (each episode a draw: recipe, variables, fault)."),
    episodes: int = typer.Option(20, min=1, help="Episodes per model."),
    seed: int = typer.Option(0, help="The campaign seed (episode i: seed + i, its draw from the seed and i)."),
    model: list[str] = typer.Option(
        ["plant"],
        "--model",
        "-m",
        help="Model for the operators (repeatable); 'plant': every agent the model its plant names; "
        "'sop-program': the SOP program as the reference row.",
    ),
    fault_rate: float | None = typer.Option(None, min=0.0, max=1.0, help="Share of episodes with a fault (spec)."),
    planner: str = typer.Option("model", help="Who plans the order: model (the same model) or recipe (its plan)."),
    out: Path = typer.Option(Path("runs/bench"), "--dir", help="The campaign folder (resumed if it exists)."),
    jobs: int = typer.Option(1, min=0, help="Worker processes (0: in this process)."),
    max_sim_s: float = typer.Option(1500.0, help="Plant seconds before an episode is stuck."),
    settle_s: float = typer.Option(30.0, help="Plant seconds the loop goes on after an alert stopped an order."),
    jitter_s: float = typer.Option(
        5.0, "--jitter", min=0.0, help="Scenario file: arrivals of episodes after the first up to this late (s)."
    ),
    decide_on: str | None = typer.Option(
        None, help="Every operator's decide_on over the plant's: every_event or sop_events."
    ),
    repeat_s: float | None = typer.Option(
        None, min=0.0, help="Every operator's repeat_s over the plant's (plant seconds; 0: off)."
    ),
    only: list[str] = typer.Option(
        [], "--only", help="Run just this episode (its id or the start of it, e.g. 0017; repeatable)."
    ),
    no_record: bool = typer.Option(False, "--no-record", help="Write no .rrd recordings."),
    json_out: Path | None = typer.Option(None, "--json", help="Also write the report here."),
    html: Path | None = typer.Option(None, help="Write the verdict bars and plant-time distribution (HTML)."),
    harvest: Path | None = typer.Option(
        None, help="Write every decision of a non-success episode, labelled by the SOP program, as test cases."
    ),
) -> None:
    """Run (or resume) a campaign: episodes per model, each judged from the twin's end state
    (success, safe_stop, wrong_result, unsafe, stuck, crashed); print the table with 95 %
    Wilson intervals and the ids of every miss."""
    from shopfloor.bench.campaign import Campaign, CampaignError, CampaignOptions, format_table
    from shopfloor.progress import Progress

    if (scenario is None) == (spec is None):
        fail("give exactly one of --scenario and --spec")
    if decide_on not in (None, "every_event", "sop_events"):
        fail(f"--decide-on is every_event or sop_events, not {decide_on!r}")
    if planner not in ("model", "recipe"):
        fail(f"--planner is model or recipe, not {planner!r}")
    loaded = load_or_exit(plant)
    models = list(model)
    opts = CampaignOptions(
        plant=str(plant),
        models=models,
        episodes=episodes,
        seed=seed,
        scenario=str(scenario) if scenario else None,
        spec=str(spec) if spec else None,
        fault_rate=fault_rate,
        planner=planner,
        max_sim_s=max_sim_s,
        record=not no_record,
        settle_s=settle_s,
        jitter_s=jitter_s,
        decide_on=decide_on,
        repeat_s=repeat_s,
    )
    try:
        campaign = Campaign(out, opts)
    except (CampaignError, ValueError, OSError) as exc:
        fail(str(exc))
    try:
        chosen = campaign.select(list(only))
    except CampaignError as exc:
        fail(str(exc))
    tally: dict[str, int] = {}
    progress = Progress("bench", len(chosen), unit=" episodes")
    progress.update(sum(campaign.done(j) is not None for j in chosen), "")

    def on_result(r: dict, done: int, total: int) -> None:
        tally[r["verdict"]] = tally.get(r["verdict"], 0) + 1
        progress.update(done, " ".join(f"{k} {v}" for k, v in sorted(tally.items())) + f" | last {r['id']}")

    with progress:
        report = campaign.run(jobs=jobs, on_result=on_result, only=list(only))
    typer.echo(format_table(report))
    typer.echo(f"campaign: {out} (report.json; each episode's run folder holds its events, decisions, audit)")
    if json_out:
        json_out.parent.mkdir(parents=True, exist_ok=True)
        json_out.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    if html:
        from shopfloor.bench.plot import write_html

        write_html(report, campaign.records(), html)
        typer.echo(f"wrote {html}")
    if harvest:
        from shopfloor.bench.harvest import harvest_failures

        n = harvest_failures(campaign, loaded, harvest)
        typer.echo(f"harvested {n} cases into {harvest}")


@app.command("replay")
def replay(
    run: Path = typer.Argument(..., help="A run folder (events.jsonl, decisions.jsonl): demo, up or a bench episode."),
    plant: Path = typer.Option(..., "--plant", help="The plant file the run was made with."),
    model: str = typer.Option(..., "--model", "-m", help="The model to ask again ('sop-program' too)."),
    closed: bool = typer.Option(False, help="Run the episode again in the loop (needs the run's scenario.yaml)."),
    out: Path | None = typer.Option(
        None, "--dir", help="Where the closed-loop run goes (default: RUN-replay-<model>)."
    ),
    limit: int | None = typer.Option(None, min=1, help="Only the first N decisions (open loop)."),
    json_out: Path | None = typer.Option(None, "--json", help="Write the comparison here."),
) -> None:
    """Ask another model every decision of a recorded run on the prompts it had (open loop) and
    show where they differ; or, with --closed, run the scenario again and diff the event logs."""
    from shopfloor.bench.campaign import slug
    from shopfloor.bench.replay import ReplayError, replay_closed, replay_open
    from shopfloor.llm.backends import backend_for

    loaded = load_or_exit(plant)
    try:
        if closed:
            target = out or run.parent / f"{run.name}-replay-{slug(model)}"
            result = replay_closed(run, loaded, model, target)
            if result["identical"]:
                typer.echo(f"closed loop: the same {result['events'][0]} events; verdicts {result['verdicts']}")
            else:
                d = result["first_difference"]
                typer.echo(
                    f"closed loop: {result['events'][0]} vs {result['events'][1]} events; first difference at line "
                    f"{d['line']}:\n  recorded: {d['recorded']}\n  replayed: {d['replayed']}\n"
                    f"verdicts {result['verdicts']} (replayed run: {target})"
                )
        else:
            backend = backend_for(model, loaded)
            res = replay_open(run, loaded, backend, model, limit=limit)
            result = res.as_dict()
            for r in res.rows:
                if not r["same"]:
                    typer.echo(
                        f"  #{r['i']} {r['agent']} t={r['t']}: recorded {r['recorded']}  replayed {r['replayed']}"
                    )
            first = res.first_divergence
            typer.echo(
                f"open loop: {res.same}/{len(res.rows)} decisions the same; prompts rebuilt exactly "
                f"{result['prompts_matched']}/{len(res.rows)}"
                + (f"; first divergence at decision #{first['i']} ({first['agent']})" if first else "")
            )
    except ReplayError as exc:
        fail(str(exc))
    if json_out:
        json_out.parent.mkdir(parents=True, exist_ok=True)
        json_out.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
