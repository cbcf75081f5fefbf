"""``shopfloor dataset ...`` and ``shopfloor record``: test cases from the twin, the reference format, exports."""

from __future__ import annotations

from pathlib import Path

import typer

from shopfloor.cli.base import app
from shopfloor.cli.common import fail, has_tags, load_cases, load_or_exit, parse_tags

dataset_app = typer.Typer(help="Datasets of test cases: import, export, generate, record.", no_args_is_help=True)


app.add_typer(dataset_app, name="dataset")


@dataset_app.command("import")
def dataset_import(
    file: Path = typer.Argument(
        ..., help="Reference-format JSON Lines (agent, id, type, events, expected_command, reference_reason)."
    ),
    plant: Path = typer.Option(..., "--plant", "-p", help="Plant YAML the test points belong to."),
    out: Path | None = typer.Option(None, "--out", "-o", help="Dataset directory (default datasets/<plant>-imported)."),
) -> None:
    """Import test points of the reference work as a dataset suite. Unknown agents or
    functions are reported, never guessed; exit 1 if any line was not imported."""
    from shopfloor.dataset import Manifest, write_dataset
    from shopfloor.dataset.importer import import_reference_jsonl

    lp = load_or_exit(plant)
    if not file.is_file():
        fail(f"{file}: no such file")
    report = import_reference_jsonl(file, lp)
    for p in report.problems:
        typer.echo(f"error: {p}", err=True)
    out = out or Path("datasets") / f"{lp.plant.name}-imported"
    manifest = write_dataset(
        out,
        {file.stem: report.cases},
        Manifest(plant=lp.plant.name, plant_digest=lp.digest, generator="import", params={"source": file.name}),
    )
    typer.echo(f"imported {len(report.cases)} cases into {out} ({manifest.counts['type']})")
    if report.problems:
        raise typer.Exit(1)


@app.command()
def record(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    scenario: Path | None = typer.Option(None, help="Scenario YAML."),
    script: Path | None = typer.Option(None, help="A file of console lines instead of typing them."),
    out: Path | None = typer.Option(None, "--out", "-o", help="Dataset directory (default datasets/<plant>-recorded)."),
    suite: str = typer.Option("recorded", help="Suite name."),
    seed: int = typer.Option(0),
) -> None:
    """Operate the plant by hand (twin and observer in lockstep) and record every call as a
    test case: `<module> <call>  # reason` (`# !reason` marks it unexpected), `wait S`,
    `until TEXT`, `task MODULE TEXT`, `log`, `describe TEXT`, `quit`."""
    from services.twin_mujoco import ScenarioError, load_scenario
    from shopfloor.dataset import Manifest, read_dataset, write_dataset
    from shopfloor.dataset.record import Recorder

    lp = load_or_exit(plant)
    try:
        sc = load_scenario(scenario, plant=lp.plant) if scenario else None
    except ScenarioError as exc:
        fail(str(exc))
    rec = Recorder(lp, sc, seed=seed, out=typer.echo)
    if script is not None:
        try:
            cases = rec.run_script(script.read_text(encoding="utf-8").splitlines())
        except OSError as exc:
            fail(f"{script}: cannot read: {exc.strerror}")
    else:
        cases = rec.console()
    out = out or Path("datasets") / f"{lp.plant.name}-recorded"
    suites = {}
    if out.is_dir():
        _, suites = read_dataset(out)
    suites[suite] = cases
    write_dataset(
        out,
        suites,
        Manifest(
            plant=lp.plant.name,
            plant_digest=lp.digest,
            generator="record",
            seed=seed,
            params={"scenario": str(scenario) if scenario else None},
        ),
    )
    typer.echo(f"recorded {len(cases)} cases into {out}/{suite}.jsonl")


@dataset_app.command("approvals")
def dataset_approvals(
    runs: list[Path] = typer.Argument(
        ..., help="Run directories (shopfloor demo / up) with audit.jsonl and events.jsonl."
    ),
    plant: Path = typer.Option(..., "--plant", "-p", help="The plant the runs ran."),
    out: Path = typer.Option(..., "--out", "-o", help="Folder: approved/ and rejected/ datasets go under it."),
    key: Path | None = typer.Option(None, help="HMAC key file the audit logs were written with."),
) -> None:
    """The human's approvals as labelled cases: each approved call with the log its operator
    saw (``approved/``, a dataset to train on) and each rejected one as a negative
    (``rejected/``: the call a person refused; never a right answer). Every audit log is
    verified first."""
    from shopfloor.dataset import Manifest, write_dataset
    from shopfloor.dataset.approvals import ApprovalsError, cases_from_run
    from shopfloor.gateway import AuditError, load_key

    lp = load_or_exit(plant)
    try:
        hmac_key = load_key(key) if key else None
    except AuditError as exc:
        fail(str(exc))
    approved: dict[str, list] = {}
    rejected: dict[str, list] = {}
    for run in runs:
        try:
            ok, no = cases_from_run(lp, run, hmac_key)
        except ApprovalsError as exc:
            fail(str(exc))
        if ok:
            approved[run.name] = ok
        if no:
            rejected[run.name] = no
    for name, suites in (("approved", approved), ("rejected", rejected)):
        manifest = Manifest(
            plant=lp.plant.name,
            plant_digest=lp.digest,
            generator=f"approvals-{name}",
            params={"runs": [str(r) for r in runs]},
        )
        write_dataset(out / name, suites, manifest)
        typer.echo(f"{name}: {sum(len(c) for c in suites.values())} cases into {out / name}")


@dataset_app.command("generate")
def dataset_generate(
    plant: Path = typer.Option(..., "--plant", "-p"),
    spec: Path | None = typer.Option(
        None,
        "--spec",
        help="Generator spec (plants/generators/<plant>.yaml); default: one derived from the plant "
        "(written to <out>/generator.yaml).",
    ),
    scenarios: int = typer.Option(100, help="Number of randomised scenarios (one suite each)."),
    seed: int = typer.Option(0),
    idle_rate: float = typer.Option(0.15, help="Share of 'nothing to do' decision points kept."),
    out: Path | None = typer.Option(None, "--out", "-o", help="Default datasets/<plant>."),
    max_cases: int | None = typer.Option(None, help="Cap on the number of cases kept."),
    unexpected_ratio: float | None = typer.Option(
        None, help="Share of unexpected cases after balancing (default: the spec's)."
    ),
    idle_by_trigger: bool = typer.Option(
        False,
        "--idle-by-trigger",
        help="Take each module's 'nothing to do' cases round robin over their triggering events.",
    ),
    idle_turns: int | None = typer.Option(
        None, help="Picks per balancing round for each module's 'nothing to do' cases (default 1: a step's share)."
    ),
    fault_rate: float | None = typer.Option(
        None, help="Share of scenarios with an injected fault (default: the spec's)."
    ),
    learner: str | None = typer.Option(
        None,
        help="On-policy data (DAgger): this model acts, the SOP "
        "teacher labels the states it reaches; every wrong answer is kept.",
    ),
    beta: float = typer.Option(0.0, help="With --learner: share of decisions the teacher makes instead."),
    intervene: bool = typer.Option(
        False,
        "--intervene",
        help="With --learner: where the learner is wrong, "
        "execute the teacher's command instead, so every later mistake is "
        "labelled too (not only a module's first).",
    ),
) -> None:
    """Generate test suites by operating the twin with the SOP teacher on randomised
    scenarios with injected faults; reproducible from the seed (see the manifest)."""
    from shopfloor.dataset.derive import DeriveError, derive, sop_coverage, spec_to_yaml
    from shopfloor.dataset.generate import generate, load_spec
    from shopfloor.dataset.model import read_dataset

    lp = load_or_exit(plant)
    if intervene and learner is None:
        fail("--intervene needs --learner (it says what happens where the learner is wrong)")
    out = out or Path("datasets") / lp.plant.name
    spec_file = spec
    try:
        if spec is None:
            derived = derive(lp, seed=seed)
            spec_file = out / "generator.yaml"
            out.mkdir(parents=True, exist_ok=True)
            spec_file.write_text(spec_to_yaml(derived.spec, derived.notes), encoding="utf-8")
            typer.echo(
                f"derived a generator spec from {plant}: {spec_file} (edit it and pass it with --spec)", err=True
            )
            sp = derived.spec
        else:
            sp = load_spec(spec)
        given = {
            "unexpected_ratio": unexpected_ratio,
            "fault_rate": fault_rate,
            "idle_by_trigger": idle_by_trigger or None,
            "idle_turns": idle_turns,
        }
        overrides = {k: v for k, v in given.items() if v is not None}
        if overrides:
            sp = sp.model_validate({**sp.model_dump(), **overrides})
    except DeriveError as exc:
        fail(f"cannot derive a generator spec: {exc}")
    except (ValueError, OSError) as exc:
        fail(str(exc))

    def progress(i, n, name, state, kept):
        typer.echo(f"[{i}/{n}] {name}: {state}, {kept} cases", err=True)

    visited: list = []

    manifest, stats = generate(
        lp,
        sp,
        out,
        scenarios,
        seed=seed,
        idle_rate=idle_rate,
        max_cases=max_cases,
        progress=progress,
        learner=learner,
        beta=beta,
        intervene=intervene,
        every_fault=learner is None,
        params={"spec": str(spec_file), "spec_derived": spec is None},
        visited=visited,
    )
    typer.echo(
        f"wrote {out}: {manifest.counts['total']['cases']} cases in {len(manifest.suites)} suites; "
        f"types {manifest.counts['type']}; faults {manifest.counts['fault']}"
    )
    _, suites = read_dataset(out)
    kept = [c for cs in suites.values() for c in cs]
    for label, cases in (("reached by the teacher", visited), ("in the dataset", kept)):
        cov = sop_coverage(lp, cases)
        typer.echo(
            f"SOP steps {label}: {sum(c['reached'] for c in cov.values())}/{sum(c['steps'] for c in cov.values())} ("
            + ", ".join(f"{m} {c['reached']}/{c['steps']}" for m, c in cov.items())
            + ")"
        )
    for f in stats.failures:
        typer.echo(f"warning: scenario failed: {f}", err=True)


@dataset_app.command("derive-spec")
def dataset_derive_spec(
    plant: Path = typer.Option(..., "--plant", "-p"),
    out: Path | None = typer.Option(None, "--out", "-o", help="Spec file to write (default: print it)."),
    scenario: list[Path] = typer.Option(
        [], "--scenario", help="Scenario files to derive from (repeatable; default: the plant's scenarios/*.yaml)."
    ),
    dry_run: bool = typer.Option(
        True, "--dry-run/--no-dry-run", help="Run each recipe once to keep only the faults a run can meet."
    ),
) -> None:
    """A generator spec derived from the plant alone (its scenario files, planning examples,
    capabilities, objects and components), for `shopfloor dataset generate --spec`."""
    from shopfloor.dataset.derive import DeriveError, derive, spec_to_yaml

    lp = load_or_exit(plant)
    for s in scenario:
        if not s.is_file():
            fail(f"{s}: no such file")
    try:
        derived = derive(lp, scenario or None, dry_run=dry_run)
    except DeriveError as exc:
        fail(f"cannot derive a generator spec: {exc}")
    text = spec_to_yaml(derived.spec, derived.notes)
    if out is None:
        typer.echo(text, nl=False)
        return
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
    sp = derived.spec
    typer.echo(f"wrote {out}: {len(sp.recipes)} recipes, {len(sp.faults)} fault templates")
    for n in derived.notes:
        typer.echo(f"  {n}")


@dataset_app.command("select")
def dataset_select(
    dataset: Path = typer.Option(..., "--dataset", "-d", help="Dataset directory."),
    call: list[str] = typer.Option(
        [], "--call", help="Keep cases whose expected call is of this function (repeatable)."
    ),
    tag: list[str] = typer.Option([], "--tag", help="Keep cases whose tag KEY has VALUE (KEY=VALUE, repeatable)."),
    out: Path = typer.Option(..., "--out", "-o"),
) -> None:
    """A dataset of some cases of another, suite by suite (so each case keeps its split):
    e.g. every run_CNC decision of many generated scenarios, to train one step more."""
    from shopfloor.dataset.model import read_dataset, write_dataset

    if not call and not tag:
        fail("nothing to select by: give --call and/or --tag")
    wanted = parse_tags(tag)
    try:
        manifest, suites = read_dataset(dataset)
    except ValueError as exc:
        fail(str(exc))
    if manifest is None or not suites:
        fail(f"{dataset}: not a dataset directory (manifest.json and suites *.jsonl)")
    if out.resolve() == dataset.resolve():
        fail("--out must differ from --dataset")
    kept = {}
    for name, cases in suites.items():
        sel = [c for c in cases if (not call or c.expected.split("(", 1)[0].strip() in call) and has_tags(c, wanted)]
        if sel:
            kept[name] = sel
    if not kept:
        fail("no case matches the selection")
    from shopfloor.finetune.data import manifest_digest

    params = {
        **manifest.params,
        "selected_from": str(dataset),
        "source_manifest_sha256": manifest_digest(dataset),
        "select": {"call": call, "tag": wanted},
    }
    m = write_dataset(out, kept, manifest.model_copy(update={"params": params}))
    typer.echo(f"wrote {out}: {sum(m.suites.values())} cases in {len(m.suites)} suites")


@dataset_app.command("plans")
def dataset_plans(
    plant: Path = typer.Option(..., "--plant", "-p"),
    spec: Path = typer.Option(..., "--spec", help="Order spec (plants/generators/<plant>_orders.yaml)."),
    n: int = typer.Option(400, "--n", help="Number of distinct orders."),
    seed: int = typer.Option(0),
    out: Path | None = typer.Option(None, "--out", "-o", help="Default datasets/<plant>_plans."),
) -> None:
    """Orders and the plans that serve them, for the manager (MES) agent: drawn from the
    spec's recipes and phrasings, each plan checked against the plant; the test split
    holds phrasings training never sees."""
    from shopfloor.dataset.plans import generate_plans, load_order_spec

    lp = load_or_exit(plant)
    if n < 1:
        fail("--n must be at least 1")
    out = out or Path("datasets") / f"{lp.plant.name}_plans"
    try:
        manifest = generate_plans(lp, load_order_spec(spec), out, n, seed=seed, spec_path=spec)
    except (ValueError, OSError) as exc:
        fail(str(exc))
    typer.echo(f"wrote {out}: {n} orders; splits {manifest['counts']['split']}; recipes {manifest['counts']['recipe']}")


@dataset_app.command("export")
def dataset_export(
    dataset: Path = typer.Option(..., "--dataset", "-d", help="Dataset directory or reference-format file."),
    plant: Path = typer.Option(..., "--plant", "-p"),
    fmt: str = typer.Option("trl", "--format", "-f", help="openai | trl | hf"),
    out: Path = typer.Option(..., "--out", "-o", help="Output directory."),
    seed: int = typer.Option(0, help="Seed of the train/validation/test split by suite."),
) -> None:
    """Export for fine-tuning: OpenAI chat JSONL, TRL prompt/completion JSONL (loss on the
    completion only) or a Hugging Face datasets folder; split by suite."""
    from shopfloor.dataset.export import export

    lp = load_or_exit(plant)
    suites = load_cases(lp, dataset)
    try:
        counts = export(lp, suites, fmt, out, seed=seed)
    except (ValueError, RuntimeError) as exc:
        fail(str(exc))
    typer.echo(f"wrote {fmt} export to {out}: {counts}")
