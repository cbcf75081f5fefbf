"""The ``shopfloor`` command line: one module per command group (plant files, datasets,
evaluation, running the plant, the event log, fine-tuning), all registered on one app."""

from __future__ import annotations

import sys

from shopfloor.cli import bench, dataset, evaluate, interfaces, log, plant, run, safety, train  # noqa: E402,F401,I001  (they register commands, in this order)
from shopfloor.cli.base import app  # noqa: E402


def main() -> None:  # pragma: no cover
    app()


__all__ = ["app", "main"]

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
