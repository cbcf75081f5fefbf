"""What the command groups share: errors, loading plants and datasets, tags, bus settings, run folders."""

from __future__ import annotations

from pathlib import Path

import typer


def fail(message: str, code: int = 1) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def load_or_exit(plant: Path, check_files: bool = True):
    from shopfloor.plant.loader import PlantError, load_plant

    try:
        return load_plant(plant, check_files=check_files)
    except PlantError as exc:
        first, *rest = exc.problems
        typer.echo(f"error: {first}", err=True)
        for p in rest:
            typer.echo(f"       {p}", err=True)
        raise typer.Exit(1) from None


def dataset_plant_or_exit(dataset: Path) -> Path:
    """The plant file a dataset directory's manifest names, or exit asking for --plant."""
    from shopfloor.dataset.model import dataset_plant_file

    try:
        path = dataset_plant_file(dataset) if dataset.is_dir() else None
    except ValueError as exc:
        fail(str(exc))
    if path is None:
        fail(f"{dataset}: its manifest names no plant file (plant_file): pass --plant PLANT.yaml")
    return path


def load_cases(loaded, dataset: Path):
    """Cases of a dataset directory, or of a file in the reference JSON Lines format."""
    from shopfloor.dataset import read_dataset
    from shopfloor.dataset.importer import import_reference_jsonl

    if dataset.is_dir():
        try:
            _, suites = read_dataset(dataset)
        except ValueError as exc:
            fail(str(exc))
        if not suites:
            fail(f"{dataset}: no suites (*.jsonl) in this directory")
        return suites
    if not dataset.is_file():
        fail(f"{dataset}: no such dataset directory or file")
    report = import_reference_jsonl(dataset, loaded)
    for p in report.problems:
        typer.echo(f"warning: {p}", err=True)
    if not report.cases:
        fail(f"{dataset}: no importable test cases")
    return {dataset.stem: report.cases}


def parse_tags(tags: list[str]) -> dict[str, str]:
    """``--tag KEY=VALUE`` options as a dict (a malformed one fails with its text)."""
    wanted: dict[str, str] = {}
    for t in tags:
        key, sep, value = t.partition("=")
        if not sep or not key:
            fail(f"--tag {t!r}: expected KEY=VALUE")
        wanted[key] = value
    return wanted


def has_tags(case, wanted: dict[str, str]) -> bool:
    return all(str(case.tags.get(k)) == v for k, v in wanted.items())


def bus_config(mode: str | None, listen: list[str], connect: list[str], zenoh_config: Path | None = None):
    """The bus settings of a command; with ``--zenoh-config`` the file's mode unless ``--mode``
    was given (the options' default, peer, defers to the file)."""
    from shopfloor.bus.config import BusConfig

    if zenoh_config is not None and not zenoh_config.is_file():
        fail(f"--zenoh-config {zenoh_config}: no such file")
    if zenoh_config is not None and mode == "peer":
        mode = None
    try:
        return BusConfig(mode=mode, listen=listen, connect=connect, config_file=zenoh_config)
    except ValueError as exc:
        fail(f"bad bus settings: {exc}")


def new_run_dir(run_dir: Path | None, fresh: bool = False) -> Path:
    """The run directory (default ``runs/<timestamp>``), made; ``fresh``: one that holds no run yet."""
    import time as _time

    d = run_dir or Path("runs") / _time.strftime("%Y%m%d-%H%M%S")
    if fresh and (d / "events.jsonl").exists():
        fail(f"{d} holds a run already (events.jsonl): give another --run-dir, or remove it")
    d.mkdir(parents=True, exist_ok=True)
    return d


MODE_HELP = "Zenoh mode: peer, client (through a router) or router."
ZENOH_CONFIG_HELP = (
    "A Zenoh JSON5 configuration file (TLS / mTLS, access control; `shopfloor certs init` writes "
    "one per service); --mode/--listen/--connect override it."
)
