"""The ``shopfloor`` Typer application; the command modules of this package register on it."""

from __future__ import annotations

import typer

app = typer.Typer(
    name="shopfloor",
    help="Run industrial automation with LLM agents on a Zenoh-distributed MuJoCo digital twin.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.callback()
def main_options(
    verbose: bool = typer.Option(False, "--verbose", "-v", help="Show library chatter (llama.cpp's load log)."),
) -> None:
    """Run industrial automation with LLM agents on a Zenoh-distributed MuJoCo digital twin."""
    if verbose:
        from shopfloor.llm.local import set_verbose

        set_verbose(True)
