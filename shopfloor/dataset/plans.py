"""Orders and plans for the manager (MES) agent: make them, read them, score a plan.

An order spec (``plants/generators/<plant>_orders.yaml``, ``kind: orders``) holds recipes:
one kind of order the plant can carry out, several phrasings of it (Jinja templates) and
the plan that serves it. :func:`generate_plans` draws recipes, phrasings and variables from
a seed and writes a plan dataset: ``plans.jsonl`` (one order a line with its plan and its
split) and ``manifest.json`` (``kind: plans``). Phrasings listed as ``test_orders`` only
reach the test split; the others are split train / validation by ``validation_share``.

Every plan is checked when it is made: it must pass the manager's own validation, each
task must be writable under the plan grammar (its module's capability wording), and the
MES's routing must leave it unchanged, so the data never teaches a plan the plant would
reroute or refuse.

:func:`score_plan` scores a model's plan text the way the manager would take it: valid
(parsed and accepted), and exact (the routed task list equals the expected one).
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import random
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import Field

from shopfloor.dataset.spec import SPEC_ENV, StrictModel, load_yaml_model, render_spec
from shopfloor.llm.capabilities import matching
from shopfloor.plant.loader import LoadedPlant

PLANS_FILE = "plans.jsonl"
SPLITS = ("train", "validation", "test")
REASON_CHARS = 80  # the plan grammar's reason (shopfloor.llm.shapes.plan_gbnf)


class OrderRecipe(StrictModel):
    name: str
    weight: float = Field(1.0, gt=0)
    reason: str = Field("plan for the order", description="The plan's short rationale (at most 80 characters).")
    orders: list[str] = Field(min_length=1, description="Phrasings of the order (Jinja templates).")
    test_orders: list[str] = Field(default_factory=list, description="Phrasings only the test split gets.")
    plan: list[dict[str, str]] = Field(min_length=1)


class OrderSpec(StrictModel):
    plant: str
    kind: Literal["orders"]
    variables: dict[str, list[Any]] = Field(default_factory=dict)
    aliases: dict[str, str] = Field(
        default_factory=dict,
        description="Templates rendered from the variables "
        "first, usable by every order and plan (e.g. wp: the workpiece description).",
    )
    validation_share: float = Field(0.1, ge=0, lt=1)
    test_share: float = Field(0.15, ge=0, lt=1, description="Share of drawn orders that use a test phrasing.")
    recipes: list[OrderRecipe] = Field(min_length=1)


def load_order_spec(path: Path) -> OrderSpec:
    return load_yaml_model(path, OrderSpec)


@dataclass
class PlanCase:
    """One order with the plan that serves it (a line of ``plans.jsonl``)."""

    id: str
    order: str
    tasks: list[tuple[str, str]]
    reason: str = "plan for the order"
    split: str = "train"
    tags: dict = field(default_factory=dict)
    type: str = "plan"

    def as_json(self) -> dict:
        return {
            "id": self.id,
            "split": self.split,
            "order": self.order,
            "reason": self.reason,
            "tasks": [{"module": m, "task": t} for m, t in self.tasks],
            "tags": self.tags,
        }

    @classmethod
    def from_json(cls, obj: dict, where: str = "") -> PlanCase:
        try:
            tasks = [(str(t["module"]), str(t["task"])) for t in obj["tasks"]]
            split = obj.get("split", "train")
            if split not in SPLITS:
                raise ValueError(f"split {split!r} is not one of {', '.join(SPLITS)}")
            return cls(
                str(obj["id"]),
                str(obj["order"]),
                tasks,
                str(obj.get("reason") or "plan for the order"),
                split,
                dict(obj.get("tags") or {}),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{where}: not a plan case ({exc})") from None


def plan_json(reason: str, tasks: list[tuple[str, str]]) -> str:
    """The plan in the layout of the plan grammar and of the manager prompt's examples."""
    return (
        '{"reason": "'
        + reason
        + '", "tasks": ['
        + ", ".join('{"module": "' + m + '", "task": "' + t + '"}' for m, t in tasks)
        + "]}"
    )


# --- checking a plan against the plant -------------------------------------------------
def _manager(loaded: LoadedPlant):
    """A manager without a model: what the plant accepts and how it routes."""
    from services.agent_runner.manager import Manager

    return Manager(loaded, backend=None)


def check_plan(loaded: LoadedPlant, tasks: list[tuple[str, str]], manager=None) -> None:
    """Raise ``ValueError`` unless the manager accepts ``tasks`` as they are, the plan grammar
    can write each one, and routing changes nothing (``manager``: one to reuse)."""
    from services.agent_runner.manager import PlanError

    manager = manager or _manager(loaded)
    try:
        accepted = manager.accept(plan_json("plan", tasks))
    except PlanError as exc:
        raise ValueError(f"the manager refuses the plan: {exc}") from None
    for i, (mid, text) in enumerate(tasks):
        caps = loaded.plant.modules[mid].capabilities
        if caps and matching(caps, text) is None:
            raise ValueError(
                f"task {i} ({mid}): {text!r} is not the wording of any of its capabilities: " + "; ".join(caps)
            )
    routed = manager.route(accepted)
    if routed != accepted:
        raise ValueError(
            "the MES's routing changes this plan: it would run " + " -> ".join(f"{m}: {t}" for m, t in routed)
        )


# --- generating ------------------------------------------------------------------------
def _draw_variables(spec: OrderSpec, rng: random.Random) -> dict:
    variables = {k: rng.choice(v) for k, v in spec.variables.items()}
    for name, template in spec.aliases.items():
        variables[name] = " ".join(SPEC_ENV.from_string(template).render(**variables).split())
    return variables


def draw_plans(loaded: LoadedPlant, spec: OrderSpec, n: int, seed: int = 0) -> list[PlanCase]:
    """``n`` distinct orders with their plans (a repeated order text is drawn again)."""
    if spec.plant != loaded.plant.name:
        raise ValueError(f"the order spec is for plant {spec.plant!r}, not {loaded.plant.name!r}")
    rng = random.Random(seed)
    manager = _manager(loaded)
    seen: set[str] = set()
    out: list[PlanCase] = []
    attempts = 0
    while len(out) < n:
        attempts += 1
        if attempts > 50 * n + 100:
            raise ValueError(
                f"only {len(out)} distinct orders after {attempts} draws: the spec has too few "
                f"variables or phrasings for --n {n}"
            )
        recipe = rng.choices(spec.recipes, weights=[r.weight for r in spec.recipes])[0]
        variables = _draw_variables(spec, rng)
        test = bool(recipe.test_orders) and rng.random() < spec.test_share
        phrasings = recipe.test_orders if test else recipe.orders
        k = rng.randrange(len(phrasings))
        order = " ".join(render_spec(phrasings[k], variables).split())
        split = "test" if test else ("validation" if rng.random() < spec.validation_share else "train")
        if order in seen:
            continue
        seen.add(order)
        tasks = [(t["module"], " ".join(t["task"].split())) for t in render_spec(recipe.plan, variables)]
        reason = " ".join(render_spec(recipe.reason, variables).split())
        if len(reason) > REASON_CHARS or '"' in reason or "\\" in reason:
            raise ValueError(
                f"recipe {recipe.name}: the reason must be at most {REASON_CHARS} characters "
                "without quotes or backslashes (the plan grammar's)"
            )
        try:
            check_plan(loaded, tasks, manager)
        except ValueError as exc:
            raise ValueError(f"recipe {recipe.name}: {exc}") from None
        out.append(
            PlanCase(
                f"{len(out):04d}-{recipe.name}",
                order,
                tasks,
                reason,
                split,
                {"recipe": recipe.name, "phrasing": f"{'test' if test else 'train'}-{k}"},
            )
        )
    return out


def generate_plans(
    loaded: LoadedPlant, spec: OrderSpec, out: Path, n: int, seed: int = 0, spec_path: Path | None = None
) -> dict:
    """Draw ``n`` orders and write the plan dataset to ``out``; returns the manifest."""
    cases = draw_plans(loaded, spec, n, seed)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lines = "".join(json.dumps(c.as_json(), ensure_ascii=False) + "\n" for c in cases)
    (out / PLANS_FILE).write_text(lines, encoding="utf-8")
    manifest = {
        "kind": "plans",
        "plant": loaded.plant.name,
        "plant_digest": loaded.digest,
        "spec": str(spec_path) if spec_path else None,
        "spec_sha256": hashlib.sha256(Path(spec_path).read_bytes()).hexdigest() if spec_path else None,
        "seed": seed,
        "n": n,
        "plans_sha256": hashlib.sha256(lines.encode()).hexdigest(),
        "counts": {
            "split": dict(Counter(c.split for c in cases)),
            "recipe": dict(Counter(c.tags["recipe"] for c in cases)),
        },
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
    }
    (out / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n", encoding="utf-8")
    return manifest


# --- reading ---------------------------------------------------------------------------
def is_plan_dataset(path: Path) -> bool:
    return (Path(path) / PLANS_FILE).is_file()


def read_plans(path: Path) -> tuple[dict | None, list[PlanCase]]:
    path = Path(path)
    manifest_file = path / "manifest.json"
    manifest = json.loads(manifest_file.read_text(encoding="utf-8")) if manifest_file.is_file() else None
    cases = []
    with open(path / PLANS_FILE, encoding="utf-8") as fh:
        for i, line in enumerate(fh, 1):
            if line.strip():
                try:
                    obj = json.loads(line)
                except json.JSONDecodeError as exc:
                    raise ValueError(f"{path / PLANS_FILE}:{i}: not JSON ({exc.msg})") from None
                cases.append(PlanCase.from_json(obj, f"{path / PLANS_FILE}:{i}"))
    return manifest, cases


def load_plan_cases(path: Path, loaded: LoadedPlant) -> tuple[dict | None, list[PlanCase]]:
    """The plan cases of a dataset directory, checked against this plant (its name, and
    every expected plan against the manager's validation and routing)."""
    manifest, cases = read_plans(path)
    if manifest is not None and manifest.get("plant") not in (None, loaded.plant.name):
        raise ValueError(
            f"{path}: made for plant {manifest['plant']!r}, not {loaded.plant.name!r}; "
            f"pass --plant plants/{manifest['plant']}.yaml"
        )
    manager = _manager(loaded)
    for c in cases:
        try:
            check_plan(loaded, c.tasks, manager)
        except ValueError as exc:
            raise ValueError(f"{path}/{PLANS_FILE}: case {c.id}: {exc}") from None
    return manifest, cases


# --- scoring ---------------------------------------------------------------------------
def score_plan(loaded: LoadedPlant, text: str, expected: list[tuple[str, str]], manager=None) -> dict:
    """How the manager would take the plan ``text``: ``valid`` (accepted), ``exact`` (its
    routed tasks equal ``expected``, as routed), ``modules`` (the same sequence of modules)
    and ``error`` (why it was refused)."""
    from services.agent_runner.manager import PlanError

    manager = manager or _manager(loaded)
    want = manager.route([(m, t) for m, t in expected])
    try:
        got = manager.route(manager.accept(text))
    except PlanError as exc:
        return {"valid": False, "exact": False, "modules": False, "error": str(exc), "got": None}
    return {
        "valid": True,
        "exact": got == want,
        "modules": [m for m, _ in got] == [m for m, _ in want],
        "error": None,
        "got": [list(t) for t in got],
    }


def evaluate_plans(
    loaded: LoadedPlant,
    cases: list[PlanCase],
    backend,
    model: str,
    *,
    grammar: bool = True,
    dataset: str = "",
    progress=None,
) -> dict:
    """Plan every order with the manager as it runs (its prompt, its decoding, ``model``
    through ``backend``) and score each plan (:func:`score_plan`); the report counts valid,
    exact and same-module plans, overall and per recipe and split."""
    import time

    from services.agent_runner.manager import Manager

    manager = Manager(loaded, backend)
    manager.model = model
    manager.decoding = manager.decoding.model_copy(update={"grammar": grammar})
    rows = []
    t0 = time.perf_counter()
    for i, c in enumerate(cases):
        state = manager.plan(c.order, order_id=f"eval{i}")
        manager.orders.clear()
        if state.plan_raw:
            s = score_plan(loaded, state.plan_raw, c.tasks, manager)
        else:
            s = {"valid": False, "exact": False, "modules": False, "error": state.message, "got": None}
        rows.append(
            {
                "id": c.id,
                "order": c.order,
                "split": c.split,
                "recipe": c.tags.get("recipe"),
                **s,
                "raw": state.plan_raw[:1500],
                "latency_s": round(state.plan_latency_s, 2),
            }
        )
        if progress is not None:
            progress(i + 1, len(cases), rows[-1])

    def block(rs: list[dict]) -> dict:
        n = len(rs)
        return {
            "n": n,
            **{k: round(sum(bool(r[k]) for r in rs) / n, 4) if n else None for k in ("exact", "valid", "modules")},
        }

    groups = {}
    for key in ("recipe", "split"):
        for value in sorted({r[key] for r in rows if r[key]}):
            groups[f"{key}={value}"] = block([r for r in rows if r[key] == value])
    return {
        "kind": "plans",
        "model": model,
        "dataset": dataset,
        "grammar": grammar,
        "overall": block(rows),
        "groups": groups,
        "seconds": round(time.perf_counter() - t0, 1),
        "mean_latency_s": round(sum(r["latency_s"] for r in rows) / max(1, len(rows)), 2),
        "rows": rows,
    }


def plan_table(reports: list[dict]) -> str:
    lines = [
        "| model | decoding | n | exact % | valid % | same modules % | s per plan |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in reports:
        o = r["overall"]
        lines.append(
            f"| {r['model']} | {'grammar' if r['grammar'] else 'free-form'} | {o['n']} | "
            f"{o['exact'] * 100:.1f} | {o['valid'] * 100:.1f} | {o['modules'] * 100:.1f} | {r['mean_latency_s']} |"
        )
        for g, b in r["groups"].items():
            lines.append(
                f"|   {g} | | {b['n']} | {b['exact'] * 100:.1f} | {b['valid'] * 100:.1f} | {b['modules'] * 100:.1f} | |"
            )
    return "\n".join(lines)


def plan_misses(report: dict, limit: int = 10) -> str:
    bad = [r for r in report["rows"] if not r["exact"]]
    out = [f"{report['model']}: {len(bad)} of {len(report['rows'])} plans not exact"]
    for r in bad[:limit]:
        got = r["error"] or " -> ".join(f"{m}: {t}" for m, t in (r["got"] or []))
        out.append(f"  {r['id']}: «{r['order']}» got {got}")
    return "\n".join(out)
