"""Commands on plant files: validate, prompt, schema (they start nothing)."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from shopfloor.cli.base import app
from shopfloor.cli.common import fail, load_or_exit


@app.command()
def validate(plants: list[Path] = typer.Argument(..., help="Plant YAML files to check.")) -> None:
    """Validate plant files in stages (schema, cross references, files); start nothing.

    Prints one line per plant; on a broken plant prints `file:line:col: path: message`
    for each problem and exits 1.
    """
    failed = False
    from shopfloor.plant.loader import PlantError, load_plant

    for path in plants:
        try:
            lp = load_plant(path)
        except PlantError as exc:
            failed = True
            for p in exc.problems:
                typer.echo(f"error: {p}", err=True)
            continue
        p = lp.plant
        from shopfloor.llm.catalog import layout_mismatches

        for line in layout_mismatches(p):
            typer.echo(f"warning: {path}: {line}", err=True)
        typer.echo(
            f"ok: {path}: plant {p.name!r}, {len(p.modules)} modules, "
            f"{sum(len(m.functions) for m in p.modules.values())} functions, "
            f"{sum(len(m.events) for m in p.modules.values())} event rules, "
            f"{len(p.agents)} agents"
        )
    if failed:
        raise typer.Exit(1)


@app.command()
def prompt(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    module: str | None = typer.Option(None, "--module", "-m", help="Module id (operator prompt)."),
    agent: str | None = typer.Option(None, "--agent", "-a", help="Agent id (any role)."),
    events: Path | None = typer.Option(
        None, "--events", "-e", help="File of event lines ([scope][source][HH:MM:SS] text)."
    ),
    order: str = typer.Option("", "--order", help="Order text for the manager or summarizer."),
) -> None:
    """Print a rendered agent prompt (operator for --module, any role for --agent)."""
    from shopfloor.events import EventParseError, parse_event_log
    from shopfloor.prompts import PromptRenderer
    from shopfloor.registry import UnknownName

    lp = load_or_exit(plant)
    event_list = []
    if events is not None:
        try:
            event_list = parse_event_log(events.read_text(encoding="utf-8"))
        except OSError as exc:
            fail(f"{events}: cannot read: {exc.strerror}")
        except EventParseError as exc:
            fail(f"{events}: {exc}")
    renderer = PromptRenderer(lp)
    try:
        if agent:
            if agent not in lp.plant.agents:
                from shopfloor.registry import did_you_mean

                fail(
                    f"unknown agent {agent!r}.{did_you_mean(agent, list(lp.plant.agents))} "
                    f"Known: {', '.join(lp.plant.agents)}"
                )
            text = renderer.for_agent(agent, event_list, order)
        elif module:
            text = renderer.operator(module, event_list)
        else:
            fail("give --module MODULE or --agent AGENT")
    except UnknownName as exc:
        fail(str(exc))
    typer.echo(text)


@app.command()
def schema() -> None:
    """Print the JSON Schema of plant files (committed as schemas/plant.schema.json)."""
    from shopfloor.plant.schema import plant_json_schema

    typer.echo(json.dumps(plant_json_schema(), indent=2, sort_keys=True))


# --- shopfloor plant generate (procedurally generated plants) ---------------------------------


def _plant_group() -> typer.Typer:
    """The ``shopfloor plant`` command group, created by whichever command block asks first."""
    for info in app.registered_groups:
        if info.name == "plant" and info.typer_instance is not None:
            return info.typer_instance
    group = typer.Typer(help="Plant files made for you: generated, mutated.", no_args_is_help=True)
    app.add_typer(group, name="plant")
    return group


@_plant_group().command("generate")
def plant_generate(
    family: str = typer.Option(..., "--family", "-f", help="Topology family: line, divert or cell."),
    seed: int = typer.Option(0, "--seed", help="Seed of the first plant (the k-th plant: seed + k)."),
    count: int = typer.Option(1, "--count", "-n", min=1, help="Number of plants."),
    out: Path = typer.Option(..., "--out", "-o", help="Directory; with --count > 1, one subdirectory per plant."),
    check: bool = typer.Option(
        False,
        "--check",
        help="Also load each written plant from its directory and run its default scenario with the SOP "
        "teacher on the twin (generation always checks its draws; this checks the files as written).",
    ),
) -> None:
    """Generate plants of a topology family: plant.yaml, generator.yaml and scenarios/default.yaml
    per plant, each one checked (it loads; its default order completes with the SOP teacher on the
    twin; an invalid draw is drawn again from a derived seed)."""
    from shopfloor.dataset.procgen import FAMILIES, check_generated, generate_plant, write_generated
    from shopfloor.registry import did_you_mean

    if family not in FAMILIES:
        fail(f"unknown family {family!r}.{did_you_mean(family, list(FAMILIES))} Known: {', '.join(FAMILIES)}")
    failed = False
    for k in range(count):
        target = out if count == 1 else out / f"{family}_{seed + k}"
        try:
            gp = generate_plant(family, seed + k, out_dir=target)
        except RuntimeError as exc:
            typer.echo(f"error: {exc}", err=True)
            failed = True
            continue
        path = write_generated(gp, target)
        retried = [s for s, why in gp.attempts if why != "ok"]
        note = f" (draws {retried} were invalid; drawn from seed {gp.draw_seed})" if retried else ""
        facts = gp.facts
        typer.echo(
            f"ok: {path}: plant {gp.name!r}, {facts['domain']}, modules {', '.join(facts['modules'])}, "
            f"{facts['sop_steps']} SOP steps, one object's cycle {facts['cycle_s']:.0f} s{note}"
        )
        if check:
            why = check_generated(gp, out_dir=target)
            if why is not None:
                typer.echo(f"error: {path}: {why}", err=True)
                failed = True
            else:
                typer.echo(f"checked: {path}: loads; its default scenario completes with the SOP teacher")
    if failed:
        raise typer.Exit(1)


# --- shopfloor plant mutate (plant variants; shopfloor.dataset.variants) -----------------------


@_plant_group().command("mutate")
def plant_mutate(
    plant: Path = typer.Argument(..., help="Source plant YAML file."),
    spec: Path | None = typer.Option(None, "--spec", help="Its generator spec (plants/generators/<plant>.yaml)."),
    mutator: Path = typer.Option(Path("plants/mutators/default.yaml"), "--mutator", help="Mutator spec."),
    seed: int = typer.Option(..., "--seed", help="Seed of the first variant (the k-th has seed + k)."),
    count: int = typer.Option(1, "--count", min=1, help="Number of variants."),
    exclude: str = typer.Option("", "--exclude", help="Kinds of edit left out, comma separated (e.g. retime,reorder)."),
    out: Path = typer.Option(..., "--out", "-o", help="Folder; each variant goes to OUT/<plant>_v<seed>/."),
    check: bool = typer.Option(False, "--check", help="Run SOP-teacher episodes on the twin; reject failing variants."),
) -> None:
    """Draw plant variants (renamed parts, other run times, values, step order, wording, a
    module fewer) and write each as plant.yaml + generator.yaml + scenarios/ + variant.json."""
    import shutil

    from shopfloor.dataset.variants import check_kinds, check_variant, load_mutator, mutate, write_variant
    from shopfloor.plant.loader import PlantError

    load_or_exit(plant)
    try:
        kinds = check_kinds(exclude.split(","))
        spec_model = load_mutator(mutator)
    except ValueError as exc:
        fail(str(exc))
    if spec is not None and not spec.is_file():
        fail(f"{spec}: no such generator spec")
    rejected = 0
    for k in range(count):
        try:
            v = mutate(plant, spec, spec_model, seed + k, exclude_kinds=kinds)
        except (PlantError, ValueError, OSError) as exc:
            fail(f"variant seed {seed + k}: {exc}")
        target = out / v.name
        typer.echo(f"{v.name}: {', '.join(sorted(v.kinds())) or 'no edit'}")
        for op in v.ops:
            typer.echo(f"  {op.kind}: {op.detail}")
        for op in v.rejected:
            typer.echo(f"  (not applied) {op.kind}: {op.detail}")
        if check:
            ok, why = check_variant(v)
            typer.echo(f"  check: {'ok' if ok else 'REJECTED'}: {why}")
            if not ok:
                rejected += 1
                if target.is_dir():
                    shutil.rmtree(target)
                continue
        write_variant(v, target)
        typer.echo(f"  wrote {target}/plant.yaml")
    if check:
        typer.echo(f"{count - rejected} of {count} variants pass the twin check")
