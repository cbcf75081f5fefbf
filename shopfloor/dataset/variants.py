"""Plant variants drawn by a declared mutator: the same physics under other names, times and words.

A model trained on many variants of a plant can only be right by reading its prompt. A
mutator spec (``plants/mutators/*.yaml``, :class:`MutatorSpec`) declares the edits and
their draw ranges; each edit has a KIND so that callers can hold kinds out of training:

- ``rename``: component and sensor ids, function names and module display names, by one
  identifier map applied wherever a name appears (plant, generator spec, scenarios);
- ``retime``: numbers in SOP ``do:`` calls and the step text that states them;
- ``params``: a switch's setting values (its diverting / passing lists follow) and the
  expected alert texts;
- ``reorder``: two neighbouring SOP steps swapped (``--check`` proves the teacher still
  completes the episode on the twin);
- ``paraphrase``: SOP step texts and event sentences reworded (Jinja variables kept);
- ``module``: a module dropped with its agents, planning examples, transfers and recipes.

Edits work on the parsed YAML (anchors expanded), never on the file text; text fields are
rewritten by whole identifiers only. Every edit is followed by a load of the plant: an edit
that leaves it invalid is undone and listed as rejected, with the loader's reason.
"""

from __future__ import annotations

import ast
import itertools
import json
import os
import random
import re
import string
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jinja2
import jinja2.meta
import yaml
from pydantic import Field

from shopfloor.dataset.generate import GeneratorSpec, draw
from shopfloor.dataset.spec import StrictModel, load_yaml_model
from shopfloor.plant.loader import LoadedPlant, PlantError, parse_plant
from shopfloor.plant.models import TASK_TRIGGER_KINDS
from shopfloor.registry import did_you_mean

#: The kinds of edit, in the order they are applied (renames last: they map every name,
#: including those the other edits wrote).
KINDS = ("module", "retime", "params", "reorder", "paraphrase", "rename")


# --- the mutator spec ---------------------------------------------------------------------------


class _Op(StrictModel):
    p: float = Field(0.5, ge=0, le=1, description="Chance a variant gets this kind of edit.")


class FunctionPattern(StrictModel):
    match: str = Field(description="Regex on a whole function name.")
    to: list[str] = Field(min_length=1, description="Replacement templates (\\1 is the first group).")


class RenameSpec(_Op):
    share: float = Field(0.8, ge=0, le=1, description="Share of the candidate names renamed.")
    components: dict[str, list[str]] = Field(
        default_factory=dict, description="Component kind -> id patterns ({n} a number, {a} a letter)."
    )
    number_offsets: list[int] = Field(default_factory=lambda: [0])
    function_names: dict[str, list[str]] = Field(default_factory=dict)
    function_patterns: list[FunctionPattern] = Field(default_factory=list)
    function_words: dict[str, list[str]] = Field(default_factory=dict)
    module_words: dict[str, list[str]] = Field(default_factory=dict)


class RetimeSpec(_Op):
    share: float = Field(0.5, ge=0, le=1, description="Share of the SOP steps with numbers that change.")
    factors: dict[str, list[float]] = Field(
        default_factory=lambda: {"*": [1.5]}, description="Parameter name ('*': any) -> factors."
    )
    decimals: int = Field(0, ge=0, le=3)


class ParamsSpec(_Op):
    enum_values: dict[str, list[str]] = Field(default_factory=dict)
    alert_phrases: dict[str, list[str]] = Field(default_factory=dict)


class ReorderSpec(_Op):
    swaps: int = Field(1, ge=1)
    effects: list[str] = Field(
        default_factory=lambda: [
            "machine_check",
            "machine_status",
            "rfid_verify",
            "export_verify",
            "query_inventory",
            "query_free_shelf",
        ],
        description="Effect types of calls that may change places in a chain (they move nothing).",
    )


class ParaphraseSpec(_Op):
    share: float = Field(0.5, ge=0, le=1)
    sop: dict[str, list[str]] = Field(default_factory=dict)
    events: dict[str, list[str]] = Field(default_factory=dict)


class ModuleOpSpec(StrictModel):
    p_drop: float = Field(0.0, ge=0, le=1, description="Chance a variant drops one module.")


class MutatorSpec(StrictModel):
    name: str
    description: str = ""
    rename: RenameSpec | None = None
    retime: RetimeSpec | None = None
    params: ParamsSpec | None = None
    reorder: ReorderSpec | None = None
    paraphrase: ParaphraseSpec | None = None
    module: ModuleOpSpec | None = None


def load_mutator(path: str | Path) -> MutatorSpec:
    """A mutator spec file; a bad one is a ``ValueError`` naming file:line and field."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such mutator spec")
    return load_yaml_model(path, MutatorSpec)


def check_kinds(kinds: Iterable[str]) -> tuple[str, ...]:
    """``kinds`` as a tuple; an unknown one is a ``ValueError`` with a Did you mean."""
    out = tuple(k.strip() for k in kinds if k.strip())
    for k in out:
        if k not in KINDS:
            raise ValueError(f"unknown kind of edit {k!r}.{did_you_mean(k, KINDS)} Kinds: {', '.join(KINDS)}")
    return out


# --- the variant ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Op:
    kind: str
    detail: str

    def __str__(self) -> str:
        return f"{self.kind}: {self.detail}"


@dataclass
class Variant:
    name: str
    seed: int
    plant_text: str
    spec_text: str | None
    scenarios: dict[str, str]
    ops: list[Op]
    rejected: list[Op]
    rename: dict[str, str]
    prompts_dir: Path
    source_plant: Path
    source_spec: Path | None
    source_scenarios: list[Path]

    def kinds(self) -> set[str]:
        return {o.kind for o in self.ops}

    def load(self) -> LoadedPlant:
        return parse_plant(self.plant_text, f"<variant {self.name}>", check_files=False)


class _Dumper(yaml.SafeDumper):
    """Block style for multi-line strings (scenario templates stay readable)."""


def _str_representer(dumper: yaml.SafeDumper, value: str) -> yaml.Node:
    style = "|" if "\n" in value else None
    return dumper.represent_scalar("tag:yaml.org,2002:str", value, style=style)


_Dumper.add_representer(str, _str_representer)


def _dump(data: Any) -> str:
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=120)


def _plain(data: Any) -> Any:
    """A copy that shares no objects (YAML anchors give shared lists; edits must not leak)."""
    return json.loads(json.dumps(data, default=str))


# --- walking the data -------------------------------------------------------------------------


#: Keys whose values are the project's own vocabulary (effect types, component and trigger
#: kinds, outcomes, fault kinds...), never a plant's names, even where they read alike
#: (the effect ``export_verify`` of the function ``export_verify``).
_VOCABULARY_KEYS = {"type", "kind", "outcome", "fault", "process", "call_style", "level", "source", "placement"}


def _map_strings(data: Any, fn: Callable[[str], str]) -> Any:
    """``data`` with ``fn`` applied to every string value (not to mapping keys, nor to the
    values of :data:`_VOCABULARY_KEYS`)."""
    if isinstance(data, str):
        return fn(data)
    if isinstance(data, dict):
        return {k: v if k in _VOCABULARY_KEYS else _map_strings(v, fn) for k, v in data.items()}
    if isinstance(data, list):
        return [_map_strings(v, fn) for v in data]
    return data


def _modules_and_fragments(plant: dict) -> Iterable[dict]:
    yield from (plant.get("fragments") or {}).values()
    yield from (plant.get("modules") or {}).values()


def _steps(plant: dict) -> Iterable[tuple[str, dict, dict]]:
    for mid, m in (plant.get("modules") or {}).items():
        for proc in m.get("sop") or []:
            for st in proc.get("steps") or []:
                yield mid, proc, st


def _functions(plant: dict) -> dict[str, dict]:
    out: dict[str, dict] = {}
    for part in _modules_and_fragments(plant):
        for fn in part.get("functions") or []:
            out.setdefault(fn["name"], fn)
    return out


_IDENT_LIKE = re.compile(r"^(?:[A-Za-z]+\d+[A-Za-z0-9]*|[A-Za-z0-9]+(?:_[A-Za-z0-9]+)+)$")


def _token_re(names: Iterable[str]) -> re.Pattern | None:
    names = sorted(set(names), key=len, reverse=True)
    if not names:
        return None
    return re.compile(r"(?<![A-Za-z0-9_])(?:" + "|".join(map(re.escape, names)) + r")(?![A-Za-z0-9_])")


@dataclass
class _Renamer:
    """One identifier map applied to every string: identifier-like names (``PX3``,
    ``run_belt_1``) as whole tokens anywhere; word-like ones (``load``, ``gate``) only
    where a string is the name or calls it (``load(``); display names as phrases."""

    tokens: dict[str, str] = field(default_factory=dict)
    words: dict[str, str] = field(default_factory=dict)
    phrases: dict[str, str] = field(default_factory=dict)

    def add(self, old: str, new: str) -> None:
        (self.tokens if _IDENT_LIKE.match(old) else self.words)[old] = new

    def __call__(self, s: str) -> str:
        if s in self.words:
            return self.words[s]
        if s in self.phrases:
            return self.phrases[s]
        rx = _token_re(self.tokens)
        if rx is not None:
            s = rx.sub(lambda m: self.tokens[m.group(0)], s)
        if self.words:
            rxw = re.compile(r"(?<![A-Za-z0-9_.])(" + "|".join(map(re.escape, self.words)) + r")(?=\()")
            s = rxw.sub(lambda m: self.words[m.group(1)], s)
        for old, new in self.phrases.items():
            if " " not in old:
                continue  # one-word display names: only where a string is the name

            def case(m: re.Match, new: str = new) -> str:
                got = m.group(0)
                return new.lower() if got.islower() else new

            s = re.sub(r"(?<![A-Za-z])" + re.escape(old) + r"(?![A-Za-z])", case, s, flags=re.IGNORECASE)
        return s

    def mapping(self) -> dict[str, str]:
        return {**self.tokens, **self.words, **self.phrases}


# --- the edits --------------------------------------------------------------------------------


class _Reject(Exception):
    """An edit that does not apply to this plant (nothing to do, or it would break it)."""


@dataclass
class _State:
    plant: dict
    spec: dict | None
    scenarios: dict[str, dict]
    rng: random.Random
    ops: list[Op] = field(default_factory=list)
    rename: dict[str, str] = field(default_factory=dict)

    def snapshot(self) -> tuple:
        return _plain(self.plant), _plain(self.spec), _plain(self.scenarios), len(self.ops), dict(self.rename)

    def restore(self, snap: tuple) -> None:
        self.plant, self.spec, self.scenarios, n, self.rename = snap
        del self.ops[n:]

    def apply_all(self, fn: Callable[[str], str]) -> None:
        self.plant = _map_strings(self.plant, fn)
        if self.spec is not None:
            self.spec = _map_strings(self.spec, fn)
        self.scenarios = {k: _map_strings(v, fn) for k, v in self.scenarios.items()}


# rename ------------------------------------------------------------------------------------


def _all_names(plant: dict) -> set[str]:
    names: set[str] = set(plant.get("modules") or {}) | set(plant.get("agents") or {})
    for part in _modules_and_fragments(plant):
        names |= {c["id"] for c in part.get("components") or []}
        names |= {f["name"] for f in part.get("functions") or []}
        names |= {e["id"] for e in part.get("events") or []}
    return names


def _pattern_name(pattern: str, i: int, offset: int) -> str:
    """The ``i``-th name (from 1) of ``pattern``: ``{n}`` is ``i + offset``, ``{a}`` the i-th letter."""
    letters = string.ascii_lowercase
    a = letters[(i - 1) % 26] + ("" if i <= 26 else str((i - 1) // 26))
    return pattern.replace("{n}", str(i + offset)).replace("{a}", a)


def _templated_faults(st: _State, ren: _Renamer) -> None:
    """Fault templates of the generator spec that build a name from a variable
    (``conveyor_{{ conveyor[1] }}_run``) would build the old name from a renamed value: each
    such field becomes a lookup from the (renamed) variable values to the renamed result."""
    spec = st.spec
    if not spec or not spec.get("faults"):
        return
    env = jinja2.Environment(undefined=jinja2.StrictUndefined)
    pools = {**(spec.get("variables") or {}), **(spec.get("fault_variables") or {})}

    def fix(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: fix(v) for k, v in value.items()}
        if not isinstance(value, str) or "{" not in value:
            return value
        used = sorted(jinja2.meta.find_undeclared_variables(env.parse(value)))
        if not used or any(u not in pools for u in used):
            return value
        combos = list(itertools.product(*(pools[u] for u in used)))
        if len(combos) > 500:
            return value
        table: dict[str, str] = {}
        need = False
        for combo in combos:
            old = env.from_string(value).render(**dict(zip(used, combo)))
            new_vals = [_map_strings(_plain(v), ren) for v in combo]
            naive = env.from_string(value).render(**dict(zip(used, new_vals)))
            want = ren(old)
            need |= naive != want
            table["|".join(json.dumps(v, sort_keys=True) for v in new_vals)] = want
        if not need:
            return value
        key = " ~ '|' ~ ".join(f"({u} | tojson)" for u in used)
        return "{{ " + json.dumps(table) + "[" + key + "] }}"

    spec["faults"] = [fix(f) for f in spec["faults"]]


def _op_rename(st: _State, spec: RenameSpec) -> None:
    rng, plant = st.rng, st.plant
    taken = _all_names(plant)
    ren = _Renamer()
    details: list[str] = []

    # Components, by kind: one pattern per kind, numbered in a shuffled order.
    by_kind: dict[str, list[str]] = {}
    for part in _modules_and_fragments(plant):
        for c in part.get("components") or []:
            if _IDENT_LIKE.match(c["id"]) and c["id"] not in by_kind.get(c["kind"], []):
                by_kind.setdefault(c["kind"], []).append(c["id"])
    for kind, ids in sorted(by_kind.items()):
        patterns = spec.components.get(kind)
        if not patterns:
            continue
        pattern = rng.choice(patterns)
        offset = rng.choice(spec.number_offsets or [0])
        order = list(ids)
        rng.shuffle(order)
        for i, old in enumerate(order, 1):
            if rng.random() >= spec.share:
                continue
            new_id = _pattern_name(pattern, i, offset)
            if new_id in taken or new_id == old:
                continue
            taken.add(new_id)
            ren.add(old, new_id)
    # Functions: a whole-name table, patterns, then their words (one choice per variant).
    word_choice = {w: rng.choice(alts) for w, alts in spec.function_words.items() if rng.random() < spec.share}
    pattern_choice = [(re.compile(p.match), rng.choice(p.to)) for p in spec.function_patterns]
    for name in sorted(_functions(plant)):
        own_tokens = [ren.tokens.get(w, w) for w in name.split("_")]
        if rng.random() >= spec.share:
            kept = "_".join(own_tokens)  # a renamed component in its name is renamed all the same
            if kept != name and kept not in taken:
                taken.add(kept)
                ren.add(name, kept)
            continue
        new: str | None = None
        if name in spec.function_names:
            new = rng.choice(spec.function_names[name])
        else:
            for rx, to in pattern_choice:
                if rx.match(name):
                    new = rx.sub(to, name)
                    break
            words = (new or name).split("_")
            words = [ren.tokens.get(w, word_choice.get(w, w)) for w in words]
            new = "_".join(words)
        if not new or new == name or new in taken or not re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", new):
            continue
        taken.add(new)
        ren.add(name, new)
    # Module display names, word by word.
    names = {m["name"] for m in (plant.get("modules") or {}).values()}
    word_pick = {w: rng.choice(alts) for w, alts in spec.module_words.items()}
    for m in (plant.get("modules") or {}).values():
        old = m["name"]
        if rng.random() >= spec.share:
            continue
        new = " ".join(word_pick.get(w, w) for w in old.split())
        if new == old or new in names:
            continue
        names.add(new)
        ren.phrases[old] = new
    if not ren.mapping():
        raise _Reject("no name to rename")
    _templated_faults(st, ren)
    st.apply_all(ren)
    st.rename.update(ren.mapping())
    for old, new in ren.mapping().items():
        details.append(f"{old} -> {new}")
    st.ops.append(Op("rename", ", ".join(details)))


# retime ------------------------------------------------------------------------------------


def _number_text(v: float) -> str:
    return str(int(v)) if float(v).is_integer() else str(v)


def _numeric_args(do: str) -> list[tuple[int, int, float, int | str]]:
    """(start, end, value, position or keyword) of the literal numbers of a call's arguments."""
    try:
        tree = ast.parse(do.strip(), mode="eval")
    except SyntaxError:
        return []
    call = tree.body
    if not isinstance(call, ast.Call):
        return []
    lead = len(do) - len(do.lstrip())
    out: list[tuple[int, int, float, int | str]] = []
    args: list[tuple[int | str, ast.expr]] = [(i, a) for i, a in enumerate(call.args)]
    args += [(k.arg, k.value) for k in call.keywords if k.arg]
    for where, a in args:
        if isinstance(a, ast.Constant) and isinstance(a.value, (int, float)) and not isinstance(a.value, bool):
            out.append((lead + a.col_offset, lead + (a.end_col_offset or a.col_offset), float(a.value), where))
    return out


def _op_retime(st: _State, spec: RetimeSpec) -> None:
    rng, fns = st.rng, _functions(st.plant)
    details = []
    for mid, proc, stp in _steps(st.plant):
        do, text = stp.get("do"), stp.get("text", "")
        if not do or "{{" in do:
            continue
        fn = fns.get(do.split("(", 1)[0].strip())
        if fn is None:
            continue
        params = fn.get("params") or []
        for start, end, value, where in reversed(_numeric_args(do)):
            if rng.random() >= spec.share:
                continue
            p = params[where] if isinstance(where, int) and where < len(params) else None
            if isinstance(where, str):
                p = next((q for q in params if q["name"] == where), None)
            if p is None or p.get("type") not in ("float", "int"):
                continue
            factors = spec.factors.get(p["name"], spec.factors.get("*"))
            if not factors:
                continue
            new = round(value * rng.choice(factors), spec.decimals)
            if p.get("min") is not None:
                new = max(new, float(p["min"]))
            if p.get("max") is not None:
                new = min(new, float(p["max"]))
            if p["type"] == "int":
                new = float(round(new))
            if new == value:
                continue
            said = re.compile(rf"(?<![\w.]){re.escape(_number_text(value))}(?:\.0)?(?!\w|\.\d)")
            if len(said.findall(text)) != 1:
                continue  # the text does not state this number once: it would disagree
            do = do[:start] + _number_text(new) + do[end:]
            text = said.sub(_number_text(new), text)
            details.append(f"{mid}/{proc['name']}: {stp['do']} -> {do}")
        stp["do"], stp["text"] = do, text
    if not details:
        raise _Reject("no SOP step states a number it changes")
    _refresh_typical(st.plant)
    st.ops.append(Op("retime", "; ".join(details)))


def _refresh_typical(plant: dict) -> None:
    """A parameter's ``typical`` values are those the SOPs now call it with."""
    used: dict[tuple[str, str], set[float]] = {}
    fns = _functions(plant)
    for _, _, stp in _steps(plant):
        do = stp.get("do")
        if not do or "{{" in do:
            continue
        fn = fns.get(do.split("(", 1)[0].strip())
        if fn is None:
            continue
        params = fn.get("params") or []
        for _, _, value, where in _numeric_args(do):
            p = params[where] if isinstance(where, int) and where < len(params) else None
            if isinstance(where, str):
                p = next((q for q in params if q["name"] == where), None)
            if p is not None:
                used.setdefault((fn["name"], p["name"]), set()).add(value)
    for part in _modules_and_fragments(plant):
        for fn in part.get("functions") or []:
            for p in fn.get("params") or []:
                values = used.get((fn["name"], p["name"]))
                if p.get("typical") and values:
                    p["typical"] = [int(v) if v.is_integer() else v for v in sorted(values)]


# params ------------------------------------------------------------------------------------


def _op_params(st: _State, spec: ParamsSpec) -> None:
    rng, plant = st.rng, st.plant
    details: list[str] = []
    # Switch settings: the values of a switch_set function's `action`.
    values: dict[str, str] = {}
    for part in _modules_and_fragments(plant):
        for fn in part.get("functions") or []:
            if (fn.get("effect") or {}).get("type") != "switch_set":
                continue
            for p in fn.get("params") or []:
                for v in p.get("enum") or []:
                    if isinstance(v, str) and v in spec.enum_values and v not in values:
                        values[v] = rng.choice(spec.enum_values[v])
    enum_all = {
        v
        for part in _modules_and_fragments(plant)
        for f in part.get("functions") or []
        for p in f.get("params") or []
        for v in p.get("enum") or []
    }
    values = {k: v for k, v in values.items() if v != k and v not in enum_all}
    if values and len(set(values.values())) == len(values):
        quoted = re.compile(r"(['\"])(" + "|".join(map(re.escape, values)) + r")\1")

        def requote(s: str) -> str:
            return quoted.sub(lambda m: m.group(1) + values[m.group(2)] + m.group(1), s)

        for part in _modules_and_fragments(plant):
            for fn in part.get("functions") or []:
                if (fn.get("effect") or {}).get("type") == "switch_set":
                    for p in fn.get("params") or []:
                        p["enum"] = [values.get(v, v) if isinstance(v, str) else v for v in p.get("enum") or []]
                        p["description"] = requote(p.get("description", ""))
                    fn["examples"] = [requote(e) for e in fn.get("examples") or []]
            for c in part.get("components") or []:
                if c.get("kind") == "switch":
                    for key in ("diverting", "passing"):
                        c[key] = [values.get(v, v) for v in c.get(key) or []]
            for e in part.get("events") or []:
                where = (e.get("trigger") or {}).get("where") or {}
                for k, v in list(where.items()):
                    if isinstance(v, str) and v in values:
                        where[k] = values[v]
        word = re.compile(r"(?<![A-Za-z])(" + "|".join(map(re.escape, values)) + r")(?![A-Za-z])")
        for _, _, stp in _steps(plant):
            if stp.get("do"):
                stp["do"] = requote(stp["do"])
            if stp.get("do") is None or any(v in (stp.get("do") or "") for v in values.values()):
                stp["text"] = word.sub(lambda m: values[m.group(1)], stp.get("text", ""))
        for part in _modules_and_fragments(plant):
            part["expected_reactions"] = {k: requote(v) for k, v in (part.get("expected_reactions") or {}).items()}
        details.append("switch values " + ", ".join(f"{k} -> {v}" for k, v in values.items()))
    # Alert texts: phrases inside the expected reactions' quoted reasons.
    if spec.alert_phrases:
        changed = 0
        rx = re.compile(
            r"(?<![A-Za-z])("
            + "|".join(map(re.escape, sorted(spec.alert_phrases, key=len, reverse=True)))
            + r")(?![A-Za-z])"
        )
        for part in _modules_and_fragments(plant):
            reactions = part.get("expected_reactions") or {}
            for k, v in reactions.items():
                if rng.random() < 0.5:
                    continue
                new = re.sub(
                    r"'([^']*)'",
                    lambda m: "'" + rx.sub(lambda w: rng.choice(spec.alert_phrases[w.group(1)]), m.group(1)) + "'",
                    v,
                )
                if new != v:
                    reactions[k] = new
                    changed += 1
        if changed:
            details.append(f"{changed} alert texts reworded")
    if not details:
        raise _Reject("no switch value or alert text to change")
    st.ops.append(Op("params", "; ".join(details)))


# reorder -----------------------------------------------------------------------------------


_WHEN_TEXT = re.compile(r"^(?P<cond>(?:When|Once|As soon as|After|If)\b[^,]*), (?P<act>.+)$", re.DOTALL)


def _outcomes_of(part_events: list[dict], fn: dict) -> set[str]:
    """Ids of the outcome rules that report a call of ``fn``."""
    comp = (fn.get("effect") or {}).get("component")
    out = set()
    for e in part_events:
        t = e.get("trigger") or {}
        if t.get("kind") == "outcome" and (t.get("function") == fn["name"] or (comp and t.get("component") == comp)):
            out.add(e["id"])
    return out


def _module_parts(plant: dict, mid: str) -> tuple[dict[str, dict], list[dict]]:
    """A module's functions and event rules with those of the fragments it uses."""
    m = plant["modules"][mid]
    parts = [(plant.get("fragments") or {}).get(u) or {} for u in m.get("use") or []] + [m]
    fns = {f["name"]: f for p in parts for f in p.get("functions") or []}
    return fns, [e for p in parts for e in p.get("events") or []]


def _op_reorder(st: _State, spec: ReorderSpec) -> None:
    """Two calls of a chain swapped: ``e -> A -> (A done) -> B -> (B done) -> C`` becomes
    ``e -> B -> (B done) -> A -> (A done) -> C``, the step texts recombined from their
    condition and action halves. Only calls whose effects ``spec.effects`` lists (checks and
    queries, which commute); the twin check proves the episode still completes."""
    rng = st.rng
    candidates = []
    for mid, m in (st.plant.get("modules") or {}).items():
        fns, rules = _module_parts(st.plant, mid)
        for proc in m.get("sop") or []:
            steps = proc.get("steps") or []
            for j in range(len(steps) - 2):
                a, b, c = steps[j], steps[j + 1], steps[j + 2]
                fa = fns.get((a.get("do") or "").split("(", 1)[0].strip())
                fb = fns.get((b.get("do") or "").split("(", 1)[0].strip())
                if fa is None or fb is None or fa is fb:
                    continue
                if {fa["effect"]["type"], fb["effect"]["type"]} - set(spec.effects):
                    continue
                if b.get("when") not in _outcomes_of(rules, fa) or c.get("when") not in _outcomes_of(rules, fb):
                    continue
                if not all(_WHEN_TEXT.match(x.get("text", "")) for x in (a, b, c)):
                    continue
                candidates.append((mid, proc, j))
    if not candidates:
        raise _Reject("no two neighbouring calls of a chain that commute (reorder.effects)")
    details = []
    for mid, proc, j in rng.sample(candidates, min(spec.swaps, len(candidates))):
        a, b, c = proc["steps"][j : j + 3]
        ma, mb, mc = (_WHEN_TEXT.match(x["text"]) for x in (a, b, c))
        assert ma and mb and mc
        new_a = {"when": a["when"], "do": b["do"], "text": f"{ma['cond']}, {mb['act']}"}
        new_b = {"when": c["when"], "do": a["do"], "text": f"{mc['cond']}, {ma['act']}"}
        new_c = {"when": b["when"], "do": c["do"], "text": f"{mb['cond']}, {mc['act']}"}
        for new, old in ((new_a, b), (new_b, a), (new_c, c)):
            if old.get("reason"):
                new["reason"] = old["reason"]
        proc["steps"][j : j + 3] = [new_a, new_b, new_c]
        details.append(f"{mid}/{proc['name']}: {a['do']} and {b['do']} swapped (steps {j + 1}-{j + 3})")
    st.ops.append(Op("reorder", "; ".join(details)))


# paraphrase --------------------------------------------------------------------------------

_JINJA = re.compile(r"(\{\{.*?\}\}|\{%.*?%\})")


def _reword(text: str, table: dict[str, list[str]], rng: random.Random, share: float) -> str:
    """``text`` with phrases of ``table`` replaced (each occurrence with chance ``share``);
    Jinja expressions are left as they are."""
    if not table:
        return text
    rx = re.compile("|".join(map(re.escape, sorted(table, key=len, reverse=True))))
    parts = _JINJA.split(text)
    for i in range(0, len(parts), 2):
        parts[i] = rx.sub(lambda m: rng.choice(table[m.group(0)]) if rng.random() < share else m.group(0), parts[i])
    return "".join(parts)


def _op_paraphrase(st: _State, spec: ParaphraseSpec) -> None:
    rng, plant = st.rng, st.plant
    steps = events = 0
    for _, _, stp in _steps(plant):
        new = _reword(stp.get("text", ""), spec.sop, rng, spec.share)
        if new != stp.get("text"):
            stp["text"], steps = new, steps + 1
    patterns = [
        re.compile(p)
        for a in (plant.get("agents") or {}).values()
        for sel in ((a.get("subscription") or {}).get("include") or [])
        + ((a.get("subscription") or {}).get("exclude") or [])
        for p in sel.get("patterns") or []
    ]
    for part in _modules_and_fragments(plant):
        rules = part.get("events") or []
        texts = {e["text"] for e in rules}
        for e in rules:
            if (e.get("trigger") or {}).get("kind") in ("call", *TASK_TRIGGER_KINDS):
                continue
            new = _reword(e["text"], spec.events, rng, spec.share)
            if new == e["text"] or new in texts:
                continue
            # A subscription that selects the event by its words must still select it.
            if any(bool(p.search(e["text"])) != bool(p.search(new)) for p in patterns):
                continue
            texts.add(new)
            e["text"], events = new, events + 1
    if not steps and not events:
        raise _Reject("no SOP step or event sentence has a phrase of the table")
    st.ops.append(Op("paraphrase", f"{steps} SOP step texts and {events} event sentences reworded"))


# module ------------------------------------------------------------------------------------


def _drop_module(st: _State, mid: str) -> None:
    plant = st.plant
    modules = plant["modules"]
    gone = modules.pop(mid)
    name = gone["name"]
    plant["agents"] = {a: ag for a, ag in (plant.get("agents") or {}).items() if ag.get("module") != mid}
    plant["planning_examples"] = [
        ex for ex in plant.get("planning_examples") or [] if all(t.get("module") != mid for t in ex.get("tasks") or [])
    ]
    alt = re.compile(r"<([^<>]*\|[^<>]*)>")

    def drop_alternative(s: str) -> str:
        return alt.sub(lambda m: "<" + "|".join(a for a in m.group(1).split("|") if a != name) + ">", s)

    for m in modules.values():
        for c in m.get("components") or []:
            if str(c.get("feeds", "")).startswith(mid + "."):
                c.pop("feeds", None)
                c.pop("feeds_at", None)
        m["capabilities"] = [drop_alternative(c) for c in m.get("capabilities") or []]
        for proc in m.get("sop") or []:
            proc["done"] = [d for d in proc.get("done") or [] if not d.startswith(mid + ".")]
        m["expected_reactions"] = {
            k: v for k, v in (m.get("expected_reactions") or {}).items() if not k.startswith(mid + ".")
        }
    for part in _modules_and_fragments(plant):
        for fn in part.get("functions") or []:
            for p in fn.get("params") or []:
                if p.get("enum") and name in p["enum"]:
                    p["enum"] = [v for v in p["enum"] if v != name]
    for ag in (plant.get("agents") or {}).values():
        for sel in (ag.get("subscription") or {}).get("include") or []:
            if sel.get("scopes"):
                sel["scopes"] = [s for s in sel["scopes"] if s != name] or None
                if sel["scopes"] is None:
                    sel.pop("scopes")
    mentions = re.compile(rf"(?<![A-Za-z0-9_]){re.escape(mid)}(?![A-Za-z0-9_])")
    if st.spec is not None:
        spec = st.spec
        spec["recipes"] = [r for r in spec.get("recipes") or [] if not mentions.search(json.dumps(r))]
        if not spec["recipes"]:
            raise _Reject(f"every recipe of the generator spec needs {mid}")
        fv = spec.get("fault_variables") or {}
        for k, vals in list(fv.items()):
            fv[k] = [v for v in vals if not mentions.search(json.dumps(v))]
        empty = {k for k, v in fv.items() if not v}
        for k in empty:
            fv.pop(k)
        spec["faults"] = [
            f
            for f in spec.get("faults") or []
            if f.get("module") != mid and not any(re.search(r"\b" + k + r"\b", json.dumps(f)) for k in empty)
        ]
    st.scenarios = {k: v for k, v in st.scenarios.items() if not mentions.search(json.dumps(v))}


def _op_module(st: _State, spec: ModuleOpSpec) -> None:
    rng = st.rng
    if rng.random() >= spec.p_drop:
        raise _Reject("not drawn")
    modules = st.plant.get("modules") or {}
    if len(modules) < 2:
        raise _Reject("a one-module plant keeps its module")
    needed = {
        (fn.get("effect") or {}).get("module")
        for part in _modules_and_fragments(st.plant)
        for fn in part.get("functions") or []
    }
    candidates = [m for m, mod in modules.items() if m not in needed and not mod.get("transport")]
    rng.shuffle(candidates)
    reasons = []
    for mid in candidates:
        snap = st.snapshot()
        try:
            _drop_module(st, mid)
            _validate(st)
        except (_Reject, PlantError, ValueError) as exc:
            st.restore(snap)
            reasons.append(f"{mid}: {str(exc).splitlines()[0]}")
            continue
        st.ops.append(Op("module", f"dropped {mid}"))
        return
    raise _Reject("no module can be dropped" + (f" ({'; '.join(reasons)})" if reasons else ""))


# --- validity -------------------------------------------------------------------------------


def _validate(st: _State) -> LoadedPlant:
    """Load the plant; check the generator spec's draws and the scenarios against it."""
    from services.twin_mujoco import ScenarioError, parse_scenario

    loaded = parse_plant(_dump(st.plant), "<variant>", check_files=False)
    if st.spec is not None:
        try:
            gs = GeneratorSpec.model_validate(st.spec)
        except ValueError as exc:
            raise ValueError(f"generator spec: {str(exc).splitlines()[0]}") from None
        rng = random.Random(0)
        for i in range(12):
            d = draw(gs, rng, i, fault_kind=gs.faults[i % len(gs.faults)]["fault"] if gs.faults else None)
            data = yaml.safe_load(d.scenario_text)
            data.setdefault("faults", []).extend([d.fault] if d.fault else [])
            try:
                parse_scenario(yaml.safe_dump(data), f"<{d.name}>", plant=loaded.plant)
            except ScenarioError as exc:
                raise ValueError(f"generator spec draw {d.name}: {exc.problems[0]}") from None
    for name, sc in st.scenarios.items():
        try:
            parse_scenario(yaml.safe_dump(sc), name, plant=loaded.plant)
        except ScenarioError as exc:
            raise ValueError(f"scenario {name}: {exc.problems[0]}") from None
    return loaded


_OPS: dict[str, Callable[[_State, Any], None]] = {
    "module": _op_module,
    "retime": _op_retime,
    "params": _op_params,
    "reorder": _op_reorder,
    "paraphrase": _op_paraphrase,
    "rename": _op_rename,
}


def _scenario_files(plant_path: Path, name: str) -> list[Path]:
    folder = plant_path.parent / "scenarios"
    out = []
    for p in sorted(folder.glob("*.yaml")) if folder.is_dir() else []:
        try:
            data = yaml.safe_load(p.read_text(encoding="utf-8"))
        except yaml.YAMLError:
            continue
        if isinstance(data, dict) and data.get("plant") == name:
            out.append(p)
    return out


def mutate(
    plant_path: str | Path,
    spec_path: str | Path | None,
    mutator: MutatorSpec | str | Path,
    seed: int,
    exclude_kinds: Iterable[str] = (),
    scenario_paths: Iterable[str | Path] | None = None,
) -> Variant:
    """Draw one variant of the plant at ``plant_path`` (with its generator spec and scenario
    files) from ``mutator``, reproducibly from ``seed``, without the edits of ``exclude_kinds``.

    Scenario files default to those of ``<plant dir>/scenarios/`` that name the plant."""
    plant_path = Path(plant_path)
    spec = mutator if isinstance(mutator, MutatorSpec) else load_mutator(mutator)
    excluded = set(check_kinds(exclude_kinds))
    source = parse_plant(plant_path.read_text(encoding="utf-8"), str(plant_path), path=plant_path)
    plant = _plain(yaml.safe_load(plant_path.read_text(encoding="utf-8")))
    prompts_dir = source.prompts_dir
    gen = None
    if spec_path is not None:
        gen = _plain(yaml.safe_load(Path(spec_path).read_text(encoding="utf-8")))
    paths = (
        [Path(p) for p in scenario_paths]
        if scenario_paths is not None
        else _scenario_files(plant_path, source.plant.name)
    )
    scenarios = {p.name: _plain(yaml.safe_load(p.read_text(encoding="utf-8"))) for p in paths}
    rng = random.Random(f"{source.plant.name}:{seed}")
    st = _State(plant, gen, scenarios, rng)
    rejected: list[Op] = []
    for kind in KINDS:
        op_spec = getattr(spec, kind)
        if op_spec is None or kind in excluded:
            continue
        if kind != "module" and rng.random() >= op_spec.p:
            continue
        snap = st.snapshot()
        try:
            _OPS[kind](st, op_spec)
            _validate(st)
        except _Reject as exc:
            st.restore(snap)
            if str(exc) != "not drawn":
                rejected.append(Op(kind, str(exc)))
        except (PlantError, ValueError) as exc:
            st.restore(snap)
            rejected.append(Op(kind, "the plant would be invalid: " + str(exc).splitlines()[0]))
    name = f"{source.plant.name}_v{seed}"
    st.plant["plant"]["name"] = name
    st.plant["plant"]["prompts"] = str(prompts_dir)
    if st.spec is not None:
        st.spec["plant"] = name
        for r in st.spec.get("recipes") or []:
            r["scenario"] = re.sub(r"(?m)^plant: .*$", f"plant: {name}", r["scenario"])
    for sc in st.scenarios.values():
        sc["plant"] = name
    return Variant(
        name=name,
        seed=seed,
        plant_text=_dump(st.plant),
        spec_text=_dump(st.spec) if st.spec is not None else None,
        scenarios={k: _dump(v) for k, v in st.scenarios.items()},
        ops=list(st.ops),
        rejected=rejected,
        rename=dict(st.rename),
        prompts_dir=prompts_dir,
        source_plant=plant_path,
        source_spec=Path(spec_path) if spec_path is not None else None,
        source_scenarios=paths,
    )


def write_variant(variant: Variant, out_dir: str | Path) -> Path:
    """Write ``plant.yaml`` (prompts relative to it), ``generator.yaml``, ``scenarios/`` and
    ``variant.json`` (seed, edits, rename map) into ``out_dir``; return the plant file."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = yaml.safe_load(variant.plant_text)
    try:
        data["plant"]["prompts"] = os.path.relpath(variant.prompts_dir, out.resolve())
    except ValueError:  # another drive
        data["plant"]["prompts"] = str(variant.prompts_dir)
    header = f"# Plant variant {variant.name} (shopfloor plant mutate); edits in variant.json.\n"
    (out / "plant.yaml").write_text(header + _dump(data), encoding="utf-8")
    if variant.spec_text is not None:
        (out / "generator.yaml").write_text(variant.spec_text, encoding="utf-8")
    if variant.scenarios:
        (out / "scenarios").mkdir(exist_ok=True)
        for name, text in variant.scenarios.items():
            (out / "scenarios" / name).write_text(text, encoding="utf-8")
    record = {
        "name": variant.name,
        "seed": variant.seed,
        "kinds": sorted(variant.kinds()),
        "ops": [{"kind": o.kind, "detail": o.detail} for o in variant.ops],
        "rejected": [{"kind": o.kind, "reason": o.detail} for o in variant.rejected],
        "rename": variant.rename,
    }
    (out / "variant.json").write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    return out / "plant.yaml"


# --- the twin check ---------------------------------------------------------------------------


def _episodes(variant: Variant, loaded: LoadedPlant) -> list[tuple[str, str, list[dict] | None]]:
    """(name, scenario text, plan) of the fault-free episodes that check a variant."""
    if variant.spec_text is None:
        return [(name, text, None) for name, text in variant.scenarios.items()]
    gs = GeneratorSpec.model_validate(yaml.safe_load(variant.spec_text))
    runs: list[tuple[str, str, list[dict] | None]] = []
    for k, recipe in enumerate(gs.recipes):
        if recipe.situation:
            continue  # it ends with the alert it makes, by design
        calm = gs.model_copy(update={"fault_rate": 0.0, "recipes": [recipe]})
        d = draw(calm, random.Random(variant.seed * 1000 + k), k)
        data = yaml.safe_load(d.scenario_text)
        data.update(order=d.order, seed=variant.seed)
        runs.append((d.name, yaml.safe_dump(data, sort_keys=False), d.plan))
    return runs


def _run_episode(
    loaded: LoadedPlant, name: str, text: str, plan: list[dict] | None, seed: int, max_sim_s: float
) -> tuple[str, str] | None:
    """The end state of one SOP-teacher episode and its message (None: no plan to run it with)."""
    from services.twin_mujoco import ScenarioError, parse_scenario
    from shopfloor.orchestration.episode import Episode
    from shopfloor.teacher import SopTeacher

    try:
        sc = parse_scenario(text, name, plant=loaded.plant)
    except ScenarioError as exc:
        return "invalid", exc.problems[0]
    if plan is None:
        plan = next(
            ([t.model_dump() for t in ex.tasks] for ex in loaded.plant.planning_examples if ex.order == sc.order), None
        )
    if plan is None and len(loaded.plant.modules) == 1:
        plan = [{"module": next(iter(loaded.plant.modules)), "task": sc.order or ""}]
    if plan is None:
        return None
    teacher = SopTeacher(loaded, default_plan=plan)
    with Episode(loaded, lambda m: teacher, scenario=sc, seed=seed, record=False) as ep:
        result = ep.run(sc.order, max_sim_s=max_sim_s)
    return result.state, result.message


def _source_of(variant: Variant) -> Variant:
    """The variant with no edit (same seed, same draws): what the source plant does."""
    plain_spec = MutatorSpec(name="identity")
    return mutate(
        variant.source_plant, variant.source_spec, plain_spec, variant.seed, scenario_paths=variant.source_scenarios
    )


def check_variant(variant: Variant, max_sim_s: float = 600.0) -> tuple[bool, str]:
    """SOP-teacher episodes of the variant on the twin, fault-free: one draw of each recipe
    of its generator spec (every procedure an edit touched runs), or its scenario files.
    Each must complete, or, where the source plant's own episode does not complete either
    (a step the SOP program cannot take), end as the source's does. (ok, what happened)."""
    try:
        loaded = variant.load()
    except PlantError as exc:
        return False, f"invalid plant: {exc.problems[0]}"
    runs = _episodes(variant, loaded)
    if not runs:
        return False, "no generator spec and no scenario file to run"
    done = []
    source: tuple[LoadedPlant, dict] | None = None
    for name, text, plan in runs:
        got = _run_episode(loaded, name, text, plan, variant.seed, max_sim_s)
        if got is None:
            continue  # no planning example gives the plan of its order
        state, message = got
        if state != "completed":
            if source is None:
                src = _source_of(variant)
                source = (src.load(), {n: (t, p) for n, t, p in _episodes(src, src.load())})
            src_loaded, src_runs = source
            theirs = None
            if name in src_runs:
                src_text, src_plan = src_runs[name]
                theirs = _run_episode(src_loaded, name, src_text, src_plan, variant.seed, max_sim_s)
            if theirs is None or theirs[0] != state:
                return False, f"{name}: {state}: {message}"
            state = f"{state} (as the source plant)"
        done.append(f"{name}: {state}")
    if not done:
        return False, "no scenario with a known plan to run"
    return True, "; ".join(done)
