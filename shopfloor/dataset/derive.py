"""A generator spec derived from the plant alone, for plants nobody wrote a spec for.

``shopfloor dataset generate --plant P`` without ``--spec`` (and ``shopfloor dataset
derive-spec``) build a :class:`~shopfloor.dataset.generate.GeneratorSpec` from what the plant
declares, so that a new plant file can be labelled by the SOP teacher on the twin at once:

- **recipes** from the plant's scenario files (``plants/scenarios/*.yaml`` whose ``plant:`` is
  this plant): each keeps its inventory, arrivals and faults, with arrival times jittered
  (order kept), shelf positions drawn, and each arriving object drawn from the objects of
  the same kind in all its scenario files plus variants that take an SOP branch (a datum a
  check reads: ``reject: [<process>]`` for a machine's check, ``rfid_valid: false`` for a
  tag verification, ``export_ok: false`` for an export check);
- the **plan** of each recipe's order: a planning example with that order; else the order's
  own wording of capabilities; else, by analogy, the nearest planning example with the
  words that differ replaced (``black metal cube`` → ``white plastic cylinder`` in a free
  slot, ``mill`` → ``drill`` picks ``Drilling`` of ``<Drilling|Milling>``); every plan is
  checked against the plant (capability wording, the MES's routing);
- an order's requested object is drawn too (another description of its kind, order and plan
  rewritten by the same analogy); data variants that lead to a declared expected reaction
  (the SOP does not cover them) and a requested object missing from storage become
  recipes of their own (``situation``);
- capabilities no recipe uses, of modules where work enters the plant, and planning examples
  when there is no scenario file at all, get a scenario made from the plant's topology (an
  object at the module's first sensor or belt start; a carrier and shelf stock where the
  module stores);
- **faults**: one template for every component whose kind has a fault kind
  (:data:`shopfloor.plant.faults.FAULTS`), triggered by the call of the function that acts
  on it (the first or a later call) or from the start; ``communication`` for modules that
  call a transport robot, ``electrical`` for modules with a rule that answers it.

:func:`spec_to_yaml` writes the spec for people to read and edit; :func:`sop_coverage` says
which SOP steps a dataset's cases reach.
"""

from __future__ import annotations

import ast
import difflib
import json
import random
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from shopfloor.dataset.generate import GeneratorSpec, Recipe
from shopfloor.dataset.model import TestCase
from shopfloor.dataset.plans import check_plan
from shopfloor.llm.capabilities import Choice, Slot, capability, matching
from shopfloor.plant.components import Conveyor, ProcessMachine, ProximitySensor, ShelfStorage
from shopfloor.plant.faults import FAULTS
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import Module, Param, Procedure
from shopfloor.sop import task_variables

#: Drawn alternatives per varied quantity (arrival times, shelf positions).
DRAWS = 8
#: Arrival-time offsets (s) a whole scenario is shifted by; each arrival is jittered within its gaps.
SHIFTS = (0, 2, 5, 9)
#: The smallest token similarity at which a planning example's plan is adapted to an order.
ANALOGY_MIN = 0.5
#: Seconds between the arrivals of a scenario made from the topology.
ARRIVAL_GAP = 15.0


class DeriveError(ValueError):
    """The plant does not say enough to derive a spec; the message says what to add."""


# --- task values ------------------------------------------------------------------------
_TASK_REF = re.compile(r"\{\{\s*task\.([A-Za-z_][A-Za-z0-9_]*)\s*\}\}")


def task_arguments(module: Module) -> dict[str, Param]:
    """The task variables a step of the module passes straight into a call (``do:
    "heat({{ task.temperature }})"``), each with the function parameter it fills."""
    fns = {f.name: f for f in module.functions}
    out: dict[str, Param] = {}
    for proc in module.sop:
        for st in proc.steps:
            if not st.do or "task." not in st.do:
                continue
            refs = {f"__task_{m.group(1)}__": m.group(1) for m in _TASK_REF.finditer(st.do)}
            text = _TASK_REF.sub(lambda m: f"__task_{m.group(1)}__", st.do)
            try:
                call = ast.parse(text.strip(), mode="eval").body
            except SyntaxError:
                continue  # a template with logic (``{% if %}``, a filter): not a plain argument
            if not isinstance(call, ast.Call) or not isinstance(call.func, ast.Name) or call.func.id not in fns:
                continue
            params = fns[call.func.id].params
            args = [(params[i] if i < len(params) else None, a) for i, a in enumerate(call.args)]
            by_name = {p.name: p for p in params}
            args += [(by_name.get(k.arg or ""), k.value) for k in call.keywords]
            for param, node in args:
                name = node.id if isinstance(node, ast.Name) else node.value if isinstance(node, ast.Constant) else None
                if param is not None and isinstance(name, str) and name in refs:
                    out.setdefault(refs[name], param)
    return out


def _nice_step(value: float) -> float:
    """The step a value is written to: 850 -> 10, 1200 -> 100, 2.5 -> 0.5, 7 -> 1."""
    if value != int(value):
        return 0.5 if (value * 2) == int(value * 2) else 0.1
    v, step = abs(int(value)), 1
    while v and v % (step * 10) == 0:
        step *= 10
    return float(step)


def _value_draws(param: Param, given: str, rng: random.Random, n: int) -> list[str]:
    """Other values of a task variable, as text: within the parameter's range at the given
    value's step for a number, the enum's values, or strings of the given one's shape (each
    letter another letter, each digit another digit) for a free string."""
    if param.enum:
        return [str(v) for v in param.enum if str(v) != given]
    if param.type in ("int", "float"):
        try:
            x = float(given)
        except ValueError:
            return []
        lo = param.min if param.min is not None else x * 0.7
        hi = param.max if param.max is not None else x * 1.3
        step = _nice_step(x)
        k_lo, k_hi = int(-(-lo // step)), int(hi // step)
        if k_hi <= k_lo:
            return []
        picks = rng.sample(range(k_lo, k_hi + 1), min(n + 1, k_hi - k_lo + 1))
        text = [str(int(k * step)) if param.type == "int" or step >= 1 else f"{k * step:g}" for k in picks]
        return [t for t in text if t != given][:n]
    if param.type == "string" and not param.free_text and given:
        shaped: list[str] = []
        for _ in range(n * 3):
            cand = "".join(
                rng.choice("ABCDEFGHJKLMNPRSTUVWXYZ")
                if c.isupper()
                else rng.choice("abcdefghjkmnprstuvwxyz")
                if c.islower()
                else rng.choice("0123456789")
                if c.isdigit()
                else c
                for c in given
            )
            if cand != given and cand not in shaped:
                shaped.append(cand)
        return shaped[:n]
    return []


def task_value_jobs(
    loaded: LoadedPlant, order: str, tasks: list[dict], rng: random.Random, n: int = DRAWS
) -> list[dict]:
    """The order and its plan with other values of what the tasks pass into calls (a
    temperature, a batch code: see :func:`task_arguments`), each value replaced in the order's
    text and in every task's: ``[{"order", "tasks": [task text...]}]``, the given one first.
    Without them every labelled case would carry the example's value, and a model trained on
    them could answer right without reading its task. Empty when nothing varies."""
    plant = loaded.plant
    found: dict[str, tuple[str, Param]] = {}
    for t in tasks:
        module = plant.modules.get(t["module"])
        if module is None:
            continue
        args = task_arguments(module)
        values = task_variables(t["task"], patterns=module)
        for var, param in args.items():
            if var in values and var not in found:
                found[var] = (str(values[var]), param)
    choices = []
    for given, param in found.values():
        pattern = re.compile(r"(?<![\w-])" + re.escape(given) + r"(?![\w-])")
        if not pattern.search(order):
            continue
        draws = _value_draws(param, given, rng, n)
        if draws:
            choices.append((pattern, draws))
    if not choices:
        return []
    jobs = [{"order": order, "tasks": [t["task"] for t in tasks]}]
    for k in range(n - 1):
        new_order, new_tasks = order, [t["task"] for t in tasks]
        for pattern, draws in choices:
            # The value is literal text, never a group reference: escape backslashes for sub.
            value = draws[k % len(draws)].replace("\\", "\\\\")
            new_order = pattern.sub(value, new_order)
            new_tasks = [pattern.sub(value, x) for x in new_tasks]
        plan = [{"module": t["module"], "task": x} for t, x in zip(tasks, new_tasks, strict=True)]
        if _accepted(loaded, plan) and all(j["order"] != new_order for j in jobs):
            jobs.append({"order": new_order, "tasks": new_tasks})
    return jobs if len(jobs) > 1 else []


# --- sources ----------------------------------------------------------------------------
def scenario_files(loaded: LoadedPlant) -> list[Path]:
    """The scenario files of the plant: ``scenarios/*.yaml`` beside the plant file whose
    ``plant:`` is this plant's name."""
    if loaded.path is None:
        return []
    folder = loaded.path.parent / "scenarios"
    out = []
    for path in sorted(folder.glob("*.yaml")):
        try:
            data = yaml.safe_load(path.read_text(encoding="utf-8"))
        except (OSError, yaml.YAMLError):
            continue
        if isinstance(data, dict) and data.get("plant") == loaded.plant.name:
            out.append(path)
    return out


@dataclass
class Job:
    """An order with its plan."""

    order: str
    tasks: list[dict[str, str]]
    how: str  # how the plan was found


@dataclass
class Derived:
    """A derived spec and what went into it."""

    spec: GeneratorSpec
    sources: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _tokens(text: str) -> list[str]:
    return re.findall(r"\w+|[^\w\s]", text.lower())


def _stem(word: str) -> str:
    return word.lower()[:4]


def _diff_pairs(old: str, new: str) -> list[tuple[str, str]]:
    """The spans of ``old`` that ``new`` words differently, as (old words, new words)."""
    a, b = _tokens(old), _tokens(new)
    pairs: list[tuple[str, str]] = []
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(None, a, b, autojunk=False).get_opcodes():
        if tag == "equal":
            continue
        pairs.append((" ".join(a[i1:i2]), " ".join(b[j1:j2])))
    return pairs


def _adapt_task(module: Module, task: str, pairs: list[tuple[str, str]]) -> str:
    """``task`` with the slot values that the order's changed words name replaced."""
    cap = matching(module.capabilities, task) if module.capabilities else None
    if cap is None:
        return task
    values = list(cap.match(task) or ())
    for k, (slot, value) in enumerate(zip(cap.slots, values, strict=True)):
        low = value.lower()
        for old, new in pairs:
            if not old or not new:
                continue
            if isinstance(slot, Slot) and old in low:
                values[k] = re.sub(re.escape(old), new, value, flags=re.I)
                break
            if isinstance(slot, Choice) and any(_stem(w) == _stem(low) for w in old.split()):
                hit = [o for o in slot.options if any(_stem(w) == _stem(o) for w in new.split())]
                if hit:
                    values[k] = hit[0]
                    break
    return cap.fill(values)


def plan_for(loaded: LoadedPlant, order: str) -> Job | None:
    """The plan of ``order``: a planning example's, the order's own capability wordings, or
    the nearest planning example's adapted by analogy; None if none is accepted."""
    plant = loaded.plant
    for ex in plant.planning_examples:
        if ex.order.strip().lower() == order.strip().lower():
            return Job(order, [t.model_dump() for t in ex.tasks], "planning example")
    # The order in the modules' own capability wording (a one-task order, or tasks listed).
    found: list[tuple[int, str, str]] = []
    for mid, m in plant.modules.items():
        for template in m.capabilities:
            for hit in capability(template).regex.finditer(order):
                found.append((hit.start(), mid, hit.group(0)))
    if found:
        tasks = [{"module": mid, "task": text} for _, mid, text in sorted(found)]
        if _accepted(loaded, tasks):
            return Job(order, tasks, "capability wording")
    scored = sorted(
        plant.planning_examples,
        key=lambda ex: -difflib.SequenceMatcher(None, _tokens(ex.order), _tokens(order)).ratio(),
    )
    for ex in scored:
        if difflib.SequenceMatcher(None, _tokens(ex.order), _tokens(order)).ratio() < ANALOGY_MIN:
            break
        adapted = analogy(loaded, ex.order, [t.model_dump() for t in ex.tasks], order)
        if adapted is not None:
            return Job(order, adapted, f"analogy with {ex.order!r}")
    return None


def analogy(loaded: LoadedPlant, old_order: str, old_tasks: list[dict], new_order: str) -> list[dict] | None:
    """``old_tasks`` (the plan of ``old_order``) adapted to ``new_order``; None if the plant
    does not accept the result."""
    pairs = _diff_pairs(old_order, new_order)
    tasks = [
        {"module": t["module"], "task": _adapt_task(loaded.plant.modules[t["module"]], t["task"], pairs)}
        for t in old_tasks
    ]
    return tasks if _accepted(loaded, tasks) else None


def _accepted(loaded: LoadedPlant, tasks: list[dict]) -> bool:
    try:
        check_plan(loaded, [(t["module"], t["task"]) for t in tasks])
    except (ValueError, KeyError):
        return False
    return True


# --- what the plant's checks read on an object ---------------------------------------------
@dataclass(frozen=True)
class Knob:
    """A datum on an object that a check of the plant reads, and the outcome it leads to."""

    module: str
    rule: str  # the event rule that reports the outcome
    data: tuple[tuple[str, Any], ...]
    branch: bool  # an SOP step answers it (else: a declared expected reaction)


def knobs(loaded: LoadedPlant) -> list[Knob]:
    """The data variants of objects that make a check of the plant come out the other way."""
    out: list[Knob] = []
    for mid, m in loaded.plant.modules.items():
        comps = m.component_map
        steps = {st.when for p in m.sop for st in p.steps}
        for fn in m.functions:
            eff = fn.effect.type
            comp = comps.get(fn.effect.component or "")
            if eff == "machine_check" and isinstance(comp, ProcessMachine):
                data: tuple[tuple[str, Any], ...] = (("reject", (comp.process,)),)
                outcome = "not_verified"
            elif eff == "rfid_verify":
                data, outcome = (("rfid_valid", False),), "failed"
            elif eff == "export_verify":
                data, outcome = (("export_ok", False),), "not_verified"
            else:
                continue
            for rule in m.events:
                t = rule.trigger
                if t.kind != "outcome" or t.outcome != outcome:
                    continue
                if t.function not in (None, fn.name) or (t.component not in (None, fn.effect.component)):
                    continue
                if rule.id in steps:
                    out.append(Knob(mid, rule.id, data, True))
                elif rule.id in m.expected_reactions:
                    out.append(Knob(mid, rule.id, data, False))
    return list(dict.fromkeys(out))


def _merge(obj: dict, data: tuple[tuple[str, Any], ...]) -> dict:
    """``obj`` with ``data`` (a :attr:`Knob.data`) added to its data."""
    out = json.loads(json.dumps(obj))
    d = dict(out.get("data") or {})
    for k, v in data:
        if isinstance(v, tuple):
            d[k] = sorted(set(d.get(k, [])) | set(v))
        else:
            d[k] = v
    out["data"] = d
    return out


def _clean(obj: dict) -> dict:
    """An object without the data that makes a check fail (and the words that say so)."""
    out = json.loads(json.dumps(obj))
    d = {k: v for k, v in (out.get("data") or {}).items() if k not in ("reject", "rfid_valid", "export_ok", "defect")}
    if d:
        out["data"] = d
    else:
        out.pop("data", None)
    return out


def _unique(items: list[dict]) -> list[dict]:
    seen, out = set(), []
    for it in items:
        key = json.dumps(it, sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append(it)
    return out


# --- scenario templates ------------------------------------------------------------------
class _Template:
    """A scenario dict whose chosen values become Jinja expressions of spec variables."""

    def __init__(self) -> None:
        self.variables: dict[str, list[Any]] = {}
        self._marks: dict[str, str] = {}

    def render(self, data: dict) -> str:
        text = yaml.safe_dump(data, sort_keys=False, width=10_000, allow_unicode=True)
        for mark, expr in self._marks.items():
            text = text.replace(f"'{mark}'", expr).replace(mark, expr)
        return text


def _jittered_times(times: list[float], rng: random.Random) -> list[list[float]]:
    """``DRAWS`` sets of arrival times: the originals first, then moved earlier, never later
    (an SOP may take an object in when its task arrives, so an object that comes after that
    would wait for good), by a shift and a jitter of under a third of the gap to its
    neighbours, so the arrivals keep their order."""
    out = [list(times)]
    for _ in range(DRAWS - 1):
        shift = rng.choice(SHIFTS)
        new = []
        for i, t in enumerate(times):
            gaps = [abs(times[j] - t) for j in (i - 1, i + 1) if 0 <= j < len(times)]
            room = min([g / 3 for g in gaps] + [3.0])
            new.append(round(max(0.0, t - shift - rng.uniform(0, room)), 1))
        out.append(sorted(new) if new == sorted(new) else list(times))
    return _unique_lists(out)


def _unique_lists(items: list[list]) -> list[list]:
    out: list[list] = []
    for it in items:
        if it not in out:
            out.append(it)
    return out


def _shelf_draws(shelves: list[str], n: int, given: list[str], rng: random.Random) -> list[list[str]]:
    out = [list(given)]
    while len(out) < DRAWS and len(shelves) >= n:
        out.append(rng.sample(shelves, n))
    return out


def _object_pool(sources: list[dict], plant) -> dict[str, list[dict]]:
    """Objects of every kind in the scenario files (without their ids), by kind."""
    pool: dict[str, list[dict]] = {}
    default = next((n for n, k in plant.objects.items() if not k.carries), next(iter(plant.objects)))

    def add(obj: dict) -> None:
        o = {k: v for k, v in obj.items() if k not in ("id", "carrying")}
        kind = o.get("kind") or default
        if not plant.objects.get(kind) or plant.objects[kind].carries:
            return
        pool.setdefault(kind, []).append(o)

    for data in sources:
        for item in data.get("inventory") or []:
            add(item.get("workpiece") or {})
        for arr in data.get("arrivals") or []:
            obj = arr.get("object") or {}
            add(obj)
            if obj.get("carrying"):
                add(obj["carrying"])
    return {k: _unique(v) for k, v in pool.items()}


def _variants(obj: dict, pool: list[dict], branch: list[Knob]) -> list[dict]:
    """What may stand in an object's place: its kind's objects and their SOP-branch variants."""
    keep = {k: obj[k] for k in ("id", "kind") if k in obj}
    base = [{**o, **keep} for o in pool] or [obj]
    out = [obj] + base + [_clean(o) for o in base]
    for kn in branch:
        out += [_merge(_clean(o), kn.data) for o in base]
    return _unique(out)


def _description(obj: dict, plant) -> str:
    kind = obj.get("kind") or next((n for n, k in plant.objects.items() if not k.carries), "")
    if obj.get("description"):
        return str(obj["description"])
    parts = [str(obj[k]) for k in ("colour", "material", "shape") if obj.get(k)]
    return " ".join(parts) or kind


@dataclass
class _Source:
    name: str
    data: dict  # the scenario (plant, inventory, arrivals, faults)
    job: Job
    situation: str | None = None


def _recipe_name(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")[:40] or "recipe"


def _default_kind(plant) -> str:
    return next((n for n, k in plant.objects.items() if not k.carries), next(iter(plant.objects)))


def _slots(data: dict) -> list[tuple[str, int, dict]]:
    """The objects of a scenario that may vary: (inventory | arrivals, index, the object;
    for a carrier that carries one, the carried object)."""
    out = []
    for i, item in enumerate(data.get("inventory") or []):
        out.append(("inventory", i, item.get("workpiece") or {}))
    for i, arr in enumerate(data.get("arrivals") or []):
        obj = arr.get("object") or {}
        out.append(("arrivals", i, obj.get("carrying") or obj))
    return out


def _put(data: dict, where: str, i: int, value: Any) -> None:
    """Set the object of a slot (the carried one for a carrier that carries)."""
    if where == "inventory":
        data["inventory"][i]["workpiece"] = value
    elif "carrying" in data["arrivals"][i]["object"]:
        data["arrivals"][i]["object"]["carrying"] = value
    else:
        data["arrivals"][i]["object"] = value


def _make_recipes(
    loaded: LoadedPlant, src: _Source, pool: dict[str, list[dict]], kn: list[Knob], rng: random.Random
) -> tuple[list[Recipe], dict[str, list[Any]]]:
    """The recipes of one source: itself with its quantities drawn, and its situations."""
    plant = loaded.plant
    name = src.name
    data = json.loads(json.dumps(src.data))
    tpl = _Template()
    slots = _slots(data)
    carriers = {n for n, k in plant.objects.items() if k.carries}
    # The requested object (the first whose description the order names) is drawn with the
    # order and the plan; the others by themselves.
    low = src.job.order.lower()
    requested = next(((w, i) for w, i, o in slots if o and _description(o, plant).lower() in low), None)
    jobs: list[dict] = []
    if requested is not None:
        obj = next(o for w, i, o in slots if (w, i) == requested)
        desc = _description(obj, plant)
        keep = {k: obj[k] for k in ("id", "kind") if k in obj}
        for cand in [obj] + [{**o, **keep} for o in pool.get(obj.get("kind") or _default_kind(plant), [])]:
            order = re.sub(re.escape(desc), _description(cand, plant), src.job.order, flags=re.I)
            tasks = src.job.tasks if cand is obj else analogy(loaded, src.job.order, src.job.tasks, order)
            if tasks is not None and all(j["order"] != order for j in jobs):
                jobs.append({"order": order, "tasks": [t["task"] for t in tasks], "object": _clean(cand)})
    # Arrival times, drawn as one set (their order kept).
    arrivals = data.get("arrivals") or []
    if arrivals and all(not isinstance(a.get("t", 0), str) for a in arrivals):
        var = f"{name}_times"
        tpl.variables[var] = _jittered_times([float(a.get("t", 0)) for a in arrivals], rng)
        for i, a in enumerate(arrivals):
            a["t"] = _mark(tpl, f"{var}[{i}]")
    # Shelf positions of the inventory, per storage module.
    inventory = data.get("inventory") or []
    for mid in sorted({it["module"] for it in inventory}):
        items = [it for it in inventory if it["module"] == mid]
        shelf = next((c for c in plant.modules[mid].components if isinstance(c, ShelfStorage)), None)
        if shelf is None or any(it.get("storage") for it in items):
            continue
        var = f"{name}_{mid}_shelves"
        tpl.variables[var] = _shelf_draws(shelf.shelf_ids(), len(items), [it["position"] for it in items], rng)
        for k, it in enumerate(items):
            it["position"] = _mark(tpl, f"{var}[{k}]")
    # Objects that arrive: the kind's objects of the scenario files and their SOP-branch variants.
    branch = [k for k in kn if k.branch]
    for where, i, obj in slots:
        if not obj or (where, i) == requested or where == "inventory":
            continue
        kind = obj.get("kind") or _default_kind(plant)
        if kind in carriers:
            continue
        variants = _variants(obj, pool.get(kind, []), branch)
        if len(variants) > 1:
            var = f"{name}_{where}_{i}"
            tpl.variables[var] = variants
            _put(data, where, i, _mark(tpl, f"{var} | tojson"))
    order_t, plan_t = src.job.order, [dict(t) for t in src.job.tasks]
    if not jobs:
        # No requested object to draw: the values the tasks pass into calls are drawn instead.
        jobs = task_value_jobs(loaded, src.job.order, src.job.tasks, rng)
    if jobs:
        var = f"{name}_job"
        tpl.variables[var] = jobs
        if requested is not None:
            _put(data, requested[0], requested[1], _mark(tpl, f"{var}.object | tojson"))
        order_t = "{{ " + var + ".order }}"
        plan_t = [{"module": t["module"], "task": "{{ " + var + f".tasks[{k}] }}}}"} for k, t in enumerate(plan_t)]
    recipes = [
        Recipe(name=name, weight=1.0, order=order_t, plan=plan_t, scenario=tpl.render(data), situation=src.situation)
    ]
    # A requested object missing from storage.
    if requested is not None and requested[0] == "inventory" and not src.situation:
        rule = _missing_rule(loaded, data["inventory"][requested[1]]["module"])
        if rule is not None:
            gone = json.loads(json.dumps(data))
            del gone["inventory"][requested[1]]
            if not gone["inventory"]:
                del gone["inventory"]
            recipes.append(
                Recipe(
                    name=f"{name}_{rule}",
                    weight=0.4,
                    order=order_t,
                    plan=plan_t,
                    scenario=tpl.render(gone),
                    situation=rule,
                )
            )
    # Data a check reads on the requested object (or, with none, on the first arriving
    # object): each variant its own recipe; a branch the SOP covers, or a situation it does not.
    target = requested or next(((w, i) for w, i, o in slots if o and w == "arrivals"), None)
    modules = {t["module"] for t in src.job.tasks}
    for knob in kn:
        if target is None or (knob.branch and requested is None) or knob.module not in modules or src.situation:
            continue  # arriving objects already draw their branch variants; one situation at a time
        bad = json.loads(json.dumps(data))
        rorder, rplan = order_t, plan_t
        if target == requested and jobs:
            var = f"{name}_{knob.rule}_job"
            tpl.variables[var] = [{**j, "object": _merge(j["object"], knob.data)} for j in jobs]
            _put(bad, target[0], target[1], _mark(tpl, f"{var}.object | tojson"))
            rorder = "{{ " + var + ".order }}"
            rplan = [{"module": t["module"], "task": "{{ " + var + f".tasks[{n}] }}}}"} for n, t in enumerate(plan_t)]
        else:
            obj = next(o for w, i, o in _slots(src.data) if (w, i) == target)
            if (obj.get("kind") or _default_kind(plant)) in carriers:
                continue
            _put(bad, target[0], target[1], _merge(_clean(obj), knob.data))
        recipes.append(
            Recipe(
                name=f"{name}_{knob.rule}",
                weight=0.4,
                order=rorder,
                plan=rplan,
                scenario=tpl.render(bad),
                situation=None if knob.branch else knob.rule,
            )
        )
    return recipes, tpl.variables


def _mark(tpl: _Template, expr: str) -> str:
    mark = f"@@{len(tpl._marks)}@@"
    tpl._marks[mark] = "{{ " + expr + " }}"
    return mark


def _missing_rule(loaded: LoadedPlant, mid: str) -> str | None:
    """The expected-reaction rule of ``mid``'s inventory query that does not find the object."""
    m = loaded.plant.modules[mid]
    for fn in m.functions:
        if fn.effect.type != "query_inventory":
            continue
        for rule in m.events:
            t = rule.trigger
            if t.kind == "outcome" and t.outcome == "not_found" and t.function in (None, fn.name):
                if rule.id in m.expected_reactions:
                    return rule.id
    return None


# --- scenarios from the topology ------------------------------------------------------------
def _procedure_for(module: Module, task: str) -> Procedure | None:
    if not module.sop:
        return None
    words = {w[:5] for w in re.findall(r"[a-z]+", task.lower()) if len(w) > 3}

    def score(p: Procedure) -> int:
        own = {w[:5] for w in re.findall(r"[a-z]+", f"{p.name} {p.title or ''}".lower()) if len(w) > 3}
        return len(words & own)

    return max(module.sop, key=score)


def _fed_modules(loaded: LoadedPlant) -> set[str]:
    """Modules that another module's conveyor feeds."""
    out = set()
    for m in loaded.plant.modules.values():
        for c in m.components:
            if isinstance(c, Conveyor) and c.feeds and "." in c.feeds:
                out.add(c.feeds.split(".", 1)[0])
    return out


def synthesize(loaded: LoadedPlant, tasks: list[dict], pool: dict[str, list[dict]]) -> dict | None:
    """A scenario for a plan from the plant's topology: an object for every task of a module
    where work enters the plant (no other module's conveyor feeds it, no transport before it),
    at the sensor its procedure starts with or at its first belt's start; an empty carrier and
    the requested object in stock where the procedure looks the object up in its storage, a
    carrier carrying it where the procedure stores it. None if no task takes work in."""
    plant = loaded.plant
    fed = _fed_modules(loaded)
    default = next((n for n, k in plant.objects.items() if not k.carries), next(iter(plant.objects)))
    carrier = next((n for n, k in plant.objects.items() if k.carries), None)
    arrivals: list[dict] = []
    inventory: list[dict] = []
    transported = False
    for t in tasks:
        m = plant.modules[t["module"]]
        if m.transport:
            transported = True
            continue
        if t["module"] in fed or transported or m.task_start == "with_previous":
            continue
        conveyors = [c for c in m.components if isinstance(c, Conveyor)]
        fed_here = {c.feeds for c in conveyors if c.feeds}
        sources = [c for c in conveyors if c.id not in fed_here]
        if not sources:
            continue
        belt = sources[0]
        at: float | str = 0.05
        proc = _procedure_for(m, t["task"])
        if proc is not None and proc.steps[0].when in m.event_map:
            trig = m.event_map[proc.steps[0].when].trigger
            comp = m.component_map.get(trig.component or "")
            if trig.kind == "rising" and isinstance(comp, ProximitySensor) and comp.conveyor == belt.id:
                at = comp.id
        cap = matching(m.capabilities, t["task"]) if m.capabilities else None
        values = cap.match(t["task"]) if cap else None
        free = [v for s, v in zip(cap.slots, values or (), strict=False) if isinstance(s, Slot)] if cap else []
        wanted = pool[default][0] if pool.get(default) else {}
        obj: dict[str, Any] = {k: v for k, v in wanted.items() if k != "data"}
        called = [f for f in m.functions if proc and any(st.do and st.do.startswith(f.name + "(") for st in proc.steps)]
        effects = {f.effect.type for f in called}
        shelf = next((c for c in m.components if isinstance(c, ShelfStorage)), None)
        # The task's free text names the object where the module looks it up or checks it.
        if free and (shelf is not None or "rfid_verify" in effects):
            obj = {"description": free[0], **({"shape": wanted["shape"]} if wanted.get("shape") else {})}
        kind_obj = {"kind": default, **obj}
        if shelf is not None and carrier is not None and "query_inventory" in effects:
            position = shelf.shelf_ids()[len(inventory)]
            inventory.append({"module": t["module"], "position": position, "workpiece": kind_obj})
            thing: dict[str, Any] = {"kind": carrier}
        elif carrier is not None and "query_free_shelf" in effects:
            thing = {"kind": carrier, "carrying": kind_obj}
        else:
            thing = kind_obj
        arrivals.append(
            {"t": ARRIVAL_GAP * len(arrivals), "module": t["module"], "conveyor": belt.id, "at": at, "object": thing}
        )
    if not arrivals:
        return None
    out: dict[str, Any] = {"plant": plant.name}
    if inventory:
        out["inventory"] = inventory
    out["arrivals"] = arrivals
    return out


# --- faults ------------------------------------------------------------------------------
def _calls_per_plan(module: Module, fn: str) -> int:
    return sum(1 for p in module.sop for st in p.steps if st.do and st.do.split("(", 1)[0].strip() == fn)


def derive_faults(
    loaded: LoadedPlant, first_arrival: float, objects: int = 1
) -> tuple[list[dict], dict[str, list[Any]]]:
    """A fault template for every component of a kind that has a fault kind, and the
    module-wide faults where the plant can suffer them. A fault on a call hits the first
    call of the function, or (``call_n``) a later one where the SOP calls it more than once
    or more than one object (``objects``) passes."""
    faults: list[dict] = []
    uses_n = False
    uses_power = False
    for mid, m in loaded.plant.modules.items():
        for comp in m.components:
            kinds = [f for _, f in FAULTS.items() if f.component_kind == comp.kind]
            acting = [f for f in m.functions if f.effect.component == comp.id]
            acting.sort(key=lambda f: -_calls_per_plan(m, f.name))
            for fk in kinds:
                entry: dict[str, Any] = {"fault": fk.name, "module": mid, "component": comp.id}
                if acting and comp.kind != "proximity_sensor":
                    fn = acting[0]
                    if fk.name == "arm_pick_fail":
                        fn = next((f for f in acting if f.effect.type == "arm_pick"), fn)
                    if fk.name == "machine_fail":
                        fn = next((f for f in acting if f.effect.type == "machine_run"), fn)
                    if fk.name == "robot_load_fail":
                        fn = next((f for f in acting if f.effect.type == "robot_load"), fn)
                    many = _calls_per_plan(m, fn.name) > 1 or objects > 1
                    uses_n |= many
                    entry["on_call"] = {"function": fn.name, "n": "{{ call_n }}" if many else 1}
                else:
                    entry["t"] = 0
                faults.append(entry)
        if any(f.effect.type == "robot_request" for f in m.functions):
            faults.append({"fault": "communication", "module": mid, "t": 0})
        if any(r.trigger.kind == "fault" and r.trigger.fault == "electrical" for r in m.events):
            faults.append({"fault": "electrical", "module": mid, "t": "{{ power_at }}"})
            uses_power = True
    variables: dict[str, list[Any]] = {}
    if uses_n:
        variables["call_n"] = [1, 1, 2]
    if uses_power:
        variables["power_at"] = [round(first_arrival + d, 1) for d in (5, 15, 30, 60)]
    return faults, variables


# --- a dry run -----------------------------------------------------------------------------
@dataclass
class Probe:
    """What the SOP teacher does on each recipe as written (its first values, no fault)."""

    calls: dict[tuple[str, str], int] = field(default_factory=dict)  # (module, function) → most calls in a run
    rules: set[tuple[str, str]] = field(default_factory=set)  # (module, rule) of events its agents saw
    states: dict[str, str] = field(default_factory=dict)  # recipe → end state of the run
    cases: list[TestCase] = field(default_factory=list)


def probe(loaded: LoadedPlant, spec: GeneratorSpec, recipes: list[Recipe] | None = None, seed: int = 0) -> Probe:
    """Run each recipe once with the first value of every variable and no fault."""
    from shopfloor.dataset.generate import Draw, run_draw
    from shopfloor.dataset.spec import render_spec

    out = Probe()
    first = {k: v[0] for k, v in spec.variables.items() if v}
    for i, r in enumerate(recipes if recipes is not None else spec.recipes):
        order = " ".join(render_spec(r.order, first).split())
        d = Draw(i, r, first, order, render_spec(r.plan, first), render_spec(r.scenario, first), None)
        cases, state = run_draw(loaded, d, seed, 1.0, random.Random(seed))
        out.states[r.name] = state
        out.cases += cases
        counts: dict[tuple[str, str], int] = {}
        for c in cases:
            key = (c.point.module, c.expected.split("(", 1)[0])
            counts[key] = counts.get(key, 0) + 1
            for e in [*c.point.history, *c.point.new]:
                if e.rule:
                    out.rules.add((c.point.module, e.rule.split(".")[-1]))
        for key, n in counts.items():
            out.calls[key] = max(out.calls.get(key, 0), n)
    return out


def filter_faults(loaded: LoadedPlant, faults: list[dict], seen: Probe) -> list[dict]:
    """The faults a run can meet: on the call of a function the SOP teacher makes (on a later
    call only where it makes more than one), on a sensor whose events its agents see."""
    out = []
    for f in faults:
        m = loaded.plant.modules[f["module"]]
        comp = m.component_map.get(f.get("component") or "")
        call = f.get("on_call")
        if call:
            n = seen.calls.get((f["module"], call["function"]), 0)
            if not n:
                continue
            if n == 1:
                f = {**f, "on_call": {**call, "n": 1}}
        elif isinstance(comp, ProximitySensor):
            rules = {r.id for r in m.events if r.trigger.component == comp.id}
            if not any((f["module"], r) in seen.rules for r in rules):
                continue
        out.append(f)
    return out


# --- the spec -----------------------------------------------------------------------------
def derive(loaded: LoadedPlant, scenarios: list[Path] | None = None, seed: int = 0, dry_run: bool = True) -> Derived:
    """The spec and notes on what was used or skipped (see :func:`derive_spec`). ``dry_run``:
    run each recipe once on the twin with the SOP teacher to keep only the faults a run can
    meet (a fault on a function the SOP never reaches would only repeat a normal run)."""
    from services.twin_mujoco import ScenarioError, load_scenario

    plant = loaded.plant
    rng = random.Random(seed)
    paths = scenario_files(loaded) if scenarios is None else list(scenarios)
    notes: list[str] = []
    raw: list[tuple[Path, dict]] = []
    for path in paths:
        try:
            load_scenario(path, plant=plant)
        except ScenarioError as exc:
            raise DeriveError(f"{exc}") from None
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
        raw.append((path, data))
    pool = _object_pool([d for _, d in raw], plant)
    kn = knobs(loaded)
    sources: list[_Source] = []
    used: set[str] = set()
    for path, data in raw:
        order = data.get("order")
        if not order:
            notes.append(f"{path}: skipped: no `order:` (the generator needs the order a scenario serves)")
            continue
        job = plan_for(loaded, str(order))
        if job is None:
            notes.append(
                f"{path}: skipped: no plan for its order {order!r} (add a planning example with this order "
                "to the plant's `planning_examples:`)"
            )
            continue
        body = {k: v for k, v in data.items() if k in ("plant", "inventory", "arrivals", "faults")}
        situation = (data.get("faults") or [{}])[0].get("fault") if data.get("faults") else None
        stem = path.stem.removeprefix(plant.name + "_")
        sources.append(_Source(_recipe_name(stem), body, job, situation))
        notes.append(f"{path}: recipe {_recipe_name(stem)} (plan: {job.how})")
        used |= {t["task"] for t in job.tasks}
    # Work the scenario files do not show: planning examples (no scenario file at all), and
    # capabilities no recipe uses, of modules where work enters the plant.
    extra: list[Job] = []
    if not sources:
        extra += [
            Job(ex.order, [t.model_dump() for t in ex.tasks], f"planning example {i}")
            for i, ex in enumerate(plant.planning_examples)
        ]
    fed = _fed_modules(loaded)
    for mid, m in plant.modules.items():
        if m.transport or mid in fed or m.task_start == "with_previous":
            continue
        for template in m.capabilities:
            cap = capability(template)
            if any(cap.matches(u) for u in used) or any(any(cap.matches(t["task"]) for t in j.tasks) for j in extra):
                continue
            values = []
            for s in cap.slots:
                if isinstance(s, Choice):
                    values.append(s.options[0])
                else:
                    descs = [_description(o, plant) for objs in pool.values() for o in objs]
                    if not descs:
                        values = []
                        break
                    values.append(descs[0])
            if len(values) != len(cap.slots):
                notes.append(
                    f"{mid}: capability {template!r} not generated: no value for its slots (no object in a scenario file)"
                )
                continue
            task = cap.fill(values)
            tasks = [{"module": mid, "task": task}]
            if _accepted(loaded, tasks):
                extra.append(Job(task, tasks, f"capability of {mid}"))
    for job in extra:
        data = synthesize(loaded, job.tasks, pool)
        if data is None:
            notes.append(f"no scenario for {job.order!r}: none of its tasks takes work into the plant")
            continue
        head = job.how.split()
        name = (
            f"example_{head[-1]}"
            if job.how.startswith("planning example")
            else f"{job.tasks[0]['module']}_{_recipe_name(job.order).split('_')[0]}"
        )
        sources.append(_Source(name, data, job))
        notes.append(f"recipe {name}: scenario from the topology (plan: {job.how})")
    if not sources:
        where = (loaded.path.parent / "scenarios") if loaded.path else Path("scenarios")
        raise DeriveError(
            f"plant {plant.name!r}: nothing to derive a generator spec from: add a scenario file "
            f"({where}/{plant.name}_<name>.yaml with `plant: {plant.name}`, an `order:` and its `arrivals:`) "
            "or a planning example (`planning_examples:` in the plant, an order and its tasks) whose modules "
            "take work in" + (f"; {'; '.join(notes)}" if notes else "")
        )
    recipes: list[Recipe] = []
    variables: dict[str, list[Any]] = {}
    seen_names: set[str] = set()
    for src in sources:
        while src.name in seen_names:
            src.name += "_2"
        seen_names.add(src.name)
        rs, vs = _make_recipes(loaded, src, pool, kn, rng)
        recipes += rs
        variables.update(vs)
    firsts = [
        float(a.get("t", 0))
        for s in sources
        for a in (s.data.get("arrivals") or [])[:1]
        if not isinstance(a.get("t"), str)
    ]
    most = max((len(s.data.get("arrivals") or []) for s in sources), default=1)
    faults, fault_variables = derive_faults(loaded, min(firsts, default=0.0), most)
    spec = GeneratorSpec(
        plant=plant.name,
        variables=variables,
        recipes=recipes,
        fault_rate=0.6,
        unexpected_ratio=0.3,
        idle_turns=1,
        idle_by_trigger=False,
        faults=faults,
        fault_variables=fault_variables,
    )
    if dry_run:
        seen = probe(loaded, spec, [r for r in recipes if r.situation is None or r.situation == r.name], seed)
        kept = filter_faults(loaded, faults, seen)
        dropped = len(faults) - len(kept)
        if dropped:
            notes.append(f"{dropped} of {len(faults)} fault templates left out: a dry run never reaches them")
        used_vars = {v for f in kept for v in fault_variables if "{{ " + v + " }}" in json.dumps(f)}
        spec = spec.model_copy(
            update={"faults": kept, "fault_variables": {k: v for k, v in fault_variables.items() if k in used_vars}}
        )
        for name, state in seen.states.items():
            if state != "completed":
                notes.append(f"recipe {name}: the dry run ends {state!r} (not completed)")
    return Derived(spec, [str(p) for p, _ in raw], notes)


def derive_spec(loaded: LoadedPlant, scenarios: list[Path] | None = None) -> GeneratorSpec:
    """A generator spec from the plant alone (its scenario files, planning examples,
    capabilities, objects and components; see the module doc). ``scenarios``: the scenario
    files to use (default: the plant's, :func:`scenario_files`). :class:`DeriveError` says
    what to add where the plant gives nothing to derive from."""
    return derive(loaded, scenarios).spec


class _Dumper(yaml.SafeDumper):
    def ignore_aliases(self, data: Any) -> bool:
        return True


def _str(dumper: yaml.SafeDumper, value: str) -> yaml.ScalarNode:
    if "\n" in value:
        return dumper.represent_scalar("tag:yaml.org,2002:str", value, style="|")
    return dumper.represent_scalar("tag:yaml.org,2002:str", value)


_Dumper.add_representer(str, _str)


def spec_to_yaml(spec: GeneratorSpec, notes: list[str] | None = None) -> str:
    """The spec as a generator spec file (``--spec`` reads it back), with a header saying
    where it came from."""
    head = [
        f"# Generator spec of plant {spec.plant!r}, derived from the plant (shopfloor dataset derive-spec).",
        "# Edit it and pass it with `shopfloor dataset generate --spec`. Recipes are Jinja templates",
        "# of a scenario, its order and plan; variables are drawn per scenario, faults injected in a",
        "# fault_rate share of them.",
    ]
    head += [f"# - {n}" for n in notes or []]
    data = spec.model_dump(mode="json", exclude_defaults=True)
    data.setdefault("fault_rate", spec.fault_rate)
    data.setdefault("unexpected_ratio", spec.unexpected_ratio)
    order = ["plant", "variables", "recipes", "fault_rate", "unexpected_ratio", "faults", "fault_variables"]
    data = {k: data[k] for k in order if k in data} | {k: v for k, v in data.items() if k not in order}
    body = yaml.dump(
        data,
        Dumper=_Dumper,
        sort_keys=False,
        width=120,
        allow_unicode=True,
        default_flow_style=None,
    )
    return "\n".join(head) + "\n" + body


# --- coverage ----------------------------------------------------------------------------
def sop_coverage(loaded: LoadedPlant, cases: list[TestCase]) -> dict[str, dict[str, Any]]:
    """Per module: its SOP steps (``procedure/index: when``), the ones the sop cases reach
    (by the step's text, which the teacher gives as the reason, or its call's function for a
    step with a reason template) and the count of cases per step."""
    out: dict[str, dict[str, Any]] = {}
    for mid, m in loaded.plant.modules.items():
        steps = [(f"{p.name}/{i}: {st.when}", st) for p in m.sop for i, st in enumerate(p.steps)]
        hits: dict[str, int] = {key: 0 for key, _ in steps}
        for c in cases:
            if c.point.module != mid or c.type != "sop" or c.tags.get("idle") == "true":
                continue
            fn = c.expected.split("(", 1)[0]
            for key, st in steps:
                if c.reason == st.text[:300] or (st.reason and st.do and st.do.split("(", 1)[0].strip() == fn):
                    hits[key] += 1
        out[mid] = {
            "steps": len(steps),
            "reached": sum(1 for v in hits.values() if v),
            "missed": [k for k, v in hits.items() if not v],
            "cases": hits,
        }
    return out
