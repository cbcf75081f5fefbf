"""Imports run one way (docs/ARCHITECTURE.md, "Layers"), read from the code's own imports.

- the core (``shopfloor`` minus the application packages) imports no service and no
  application module;
- a service (``services.<name>``) imports the core and itself only: services talk to each
  other over the bus or through the core's public types;
- applications (CLI, orchestration, datasets, fine-tuning, recording, testing) may import
  anything below them;
- no module imports another module's private (``_name``) symbol;
- the core and the services hide no import of a project module inside a function (that is
  how import cycles stay hidden); applications may import lazily, for start-up time.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PROJECT = ("shopfloor", "services")
#: The application layer inside the ``shopfloor`` package; everything else there is the core.
APPLICATIONS = (
    "shopfloor.cli",
    "shopfloor.app",
    "shopfloor.orchestration",
    "shopfloor.dataset",
    "shopfloor.finetune",
    "shopfloor.recording",
    "shopfloor.testing",
    "shopfloor.bench",
    "shopfloor.interfaces",
)


@dataclass(frozen=True)
class Import:
    module: str  # the importing module
    target: str  # the imported module
    names: tuple[str, ...]
    line: int
    in_function: bool

    def where(self) -> str:
        return f"{self.module.replace('.', '/')}.py:{self.line}"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports_of(path: Path) -> list[Import]:
    mod = module_name(path)
    package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    in_function: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            in_function.update(id(n) for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom)))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append(Import(mod, target, tuple(a.name for a in node.names), node.lineno, id(node) in in_function))
        elif isinstance(node, ast.Import):
            found.extend(Import(mod, a.name, (), node.lineno, id(node) in in_function) for a in node.names)
    return [i for i in found if i.target.split(".")[0] in PROJECT]


def layer(module: str) -> str:
    if module.split(".")[0] == "services":
        return "service"
    if any(module == a or module.startswith(a + ".") for a in APPLICATIONS):
        return "application"
    return "core"


def project_imports() -> list[Import]:
    files = [p for top in PROJECT for p in sorted((ROOT / top).rglob("*.py"))]
    return [i for p in files for i in imports_of(p)]


def violations(imports: list[Import]) -> list[str]:
    problems = []
    for i in imports:
        src, dst = layer(i.module), layer(i.target)
        if src == "core" and dst != "core":
            problems.append(
                f"{i.where()}: the core imports the {dst} module {i.target}; move what it needs "
                f"into the core or invert the dependency (pass it in)"
            )
        if src == "service" and dst == "application":
            problems.append(f"{i.where()}: a service imports the application module {i.target}")
        if src == "service" and dst == "service" and i.module.split(".")[1] != i.target.split(".")[1]:
            problems.append(
                f"{i.where()}: service {i.module.split('.')[1]} imports service "
                f"{i.target.split('.')[1]} ({i.target}); talk over the bus or through a core type"
            )
        private = [n for n in i.names if n.startswith("_") and not n.startswith("__")]
        if private and i.target != i.module:
            problems.append(
                f"{i.where()}: imports private {', '.join(private)} from {i.target}; make it public "
                f"(and documented) or keep the use inside that module"
            )
        if i.in_function and src != "application":
            problems.append(
                f"{i.where()}: imports {i.target} inside a function; import it at the top "
                f"(a cycle it hides must be broken, not hidden)"
            )
    return problems


def test_imports_run_one_way():
    problems = violations(project_imports())
    assert not problems, "imports that break the layers (docs/ARCHITECTURE.md):\n" + "\n".join(problems)


@pytest.mark.parametrize(
    "module,target,names,in_function,words",
    [
        ("shopfloor.prompts", "services.observer", ("Observer",), False, "the core imports the service"),
        ("shopfloor.calls", "shopfloor.cli.common", ("fail",), False, "the core imports the application"),
        (
            "services.summarizer.service",
            "services.agent_runner.backend",
            ("ModelBackend",),
            False,
            "service summarizer imports service agent_runner",
        ),
        (
            "services.observer.core",
            "shopfloor.dataset.model",
            ("TestCase",),
            False,
            "a service imports the application",
        ),
        ("shopfloor.dataset.plans", "shopfloor.dataset.generate", ("_render",), False, "imports private _render"),
        ("shopfloor.plant.loader", "shopfloor.plant.checks", ("check",), True, "inside a function"),
    ],
)
def test_each_rule_catches_its_violation(module, target, names, in_function, words):
    """The check is not vacuous: each rule flags a made-up import that breaks it."""
    problems = violations([Import(module, target, names, 1, in_function)])
    assert len(problems) == 1 and words in problems[0], problems


def test_allowed_directions_pass():
    allowed = [
        Import("shopfloor.orchestration.episode", "services.twin_mujoco", ("Twin",), 1, True),
        Import("services.observer.core", "shopfloor.events", ("Event",), 1, False),
        Import("services.observer.core", "services.observer.rules", ("RuleBook",), 1, False),
        Import("shopfloor.cli.run", "shopfloor.orchestration.episode", ("Episode",), 1, True),
    ]
    assert violations(allowed) == []
