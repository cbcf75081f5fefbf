"""The SOP as a program: what plain automation would do, from the plant's own declarations.

:class:`RuleMatcher` reads event lines back into (rule, variables) using the rules' text
templates, so logs without structured data (imported or hand-written) can be understood.
:class:`SopProgram` answers an event history with the call of the SOP step whose ``when``
names the newest event's rule (rendering its ``do`` template with the task, the event's
data and the data of earlier events), or the module's declared expected reaction to a
fault. It is the "SOP program" baseline of evaluation, the teacher of the dataset
generator and, wrapped in :mod:`shopfloor.testing`, the scripted stand-in of plumbing tests.
"""

from __future__ import annotations

import ast
import functools
import re
from dataclasses import dataclass, field
from typing import Any

import jinja2

from shopfloor.events import Event
from shopfloor.plant.effects import EFFECTS
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import TASK_TRIGGER_KINDS, EventRule, Module, Procedure, SopStep

_EXPR = re.compile(r"\{\{\s*(.*?)\s*\}\}")
_SIMPLE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)?$")


def _call_safe(value: Any) -> Any:
    """Values go inside quoted call arguments: escape what would end the string."""
    if isinstance(value, str):
        return value.replace("\\", "\\\\").replace("'", "\\'")
    return value


_ENV = jinja2.Environment(undefined=jinja2.StrictUndefined, finalize=_call_safe)


def plain(value: Any) -> Any:
    """Event data with untrusted-text markers ({"untrusted": text}) unwrapped."""
    if isinstance(value, dict):
        if set(value) == {"untrusted"}:
            return value["untrusted"]
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


def _strip_marks(v: str) -> str:
    v = v.strip()
    if v.startswith("««") and v.endswith("»»"):
        v = v[2:-2].strip()
    return v


@dataclass(frozen=True)
class CompiledRule:
    ref: str  # rule id, or module_id.rule_id for another module's rule
    rule: EventRule
    regex: re.Pattern
    names: tuple[str | None, ...]
    literal: int  # literal characters: more literal text = more specific

    def match(self, text: str) -> dict[str, Any] | None:
        m = self.regex.match(text)
        if not m:
            return None
        out: dict[str, Any] = {"data": {}}
        for i, name in enumerate(self.names):
            if name is None:
                continue
            value = _strip_marks(m.group(i + 1))
            if "." in name:
                head, tail = name.split(".", 1)
                out.setdefault(head, {})[tail] = value
            else:
                out[name] = value
        return out


def _literal_pattern(text: str) -> str:
    """Literal template text, tolerant of the slips of real logs: case, an extra or missing
    'the', quotes around values, spacing and the final full stop."""
    out = []
    for word in re.split(r"(\s+)", text):
        if not word:
            continue
        if word.isspace():
            out.append(r"\s+(?:the\s+)?")
        elif word.lower() == "the":
            out.append(r"(?:the)?")
        else:
            out.append(re.escape(word).replace("'", "'?").replace(r"\.", r"\.?"))
    return "".join(out)


def compile_rule(ref: str, rule: EventRule) -> CompiledRule:
    """``rule``'s text template as a pattern that reads its event lines back into variables."""
    pattern, names, literal, pos = "", [], 0, 0
    for m in _EXPR.finditer(rule.text):
        lit = rule.text[pos : m.start()]
        pattern += _literal_pattern(lit)
        literal += len(lit)
        pattern += "'?(.+?)'?"
        names.append(m.group(1) if _SIMPLE.match(m.group(1)) else None)
        pos = m.end()
    tail = rule.text[pos:]
    pattern += _literal_pattern(tail)
    literal += len(tail)
    pattern = pattern.replace(r"\s+(?:the\s+)?(?:the)?\s+(?:the\s+)?", r"\s+(?:the\s+)?")
    return CompiledRule(ref, rule, re.compile("^" + pattern + r"\s*$", re.I), tuple(names), literal)


class RuleMatcher:
    """Recognise the event lines of one module's scope (its own rules and others' rules logged there)."""

    def __init__(self, loaded: LoadedPlant, module_id: str) -> None:
        plant = loaded.plant
        self.module_id = module_id
        me = plant.modules[module_id]
        rules: list[CompiledRule] = []
        for mid, m in plant.modules.items():
            for rule in m.events:
                scopes = rule.scopes
                if mid == module_id:
                    if scopes is None or me.name in scopes or any("{{" in s for s in scopes):
                        rules.append(compile_rule(rule.id, rule))
                elif scopes and (me.name in scopes or any("{{" in s for s in scopes)):
                    rules.append(compile_rule(f"{mid}.{rule.id}", rule))
        self.rules = sorted(rules, key=lambda r: -r.literal)

    def match(self, text: str) -> tuple[CompiledRule, dict[str, Any]] | None:
        for r in self.rules:
            got = r.match(text.strip())
            if got is not None:
                return r, got
        return None


_PAIR = re.compile(r"['\"]?([A-Za-z_][A-Za-z0-9_]*)['\"]?\s*[:=]\s*('[^']*'|\"[^\"]*\"|[-+0-9.]+|[A-Za-z_]+)")


class Unset(jinja2.StrictUndefined):
    """A task variable the plant declares (a named group of its ``task_patterns``) that this
    task does not set: false in a test (``task.criterion and ...``, ``is defined``), an error
    where a template writes it (a call is never filled with a missing value)."""

    def __bool__(self) -> bool:
        return False


def task_variables(
    task: str,
    params: dict[str, Any] | None = None,
    patterns: Module | list[str] | None = None,
    declared: bool = False,
) -> dict[str, Any]:
    """Variables of a task for SOP templates: its text, its ``key: value`` / ``key=value``
    pairs, what the plant's declared ``task_patterns`` read out of it (``patterns``: the
    module whose patterns apply, or the patterns themselves; named groups of each pattern
    that matches, later patterns winning) and the task's declared params.

    ``declared``: every named group of the patterns is a variable, :class:`Unset` where no
    pattern matched (for templates: the sorter's ``'divert' if task.criterion and ...`` for a
    task with no reject criterion failed to fill, and its teacher answered ``wait()``)."""
    out: dict[str, Any] = {"text": task}
    for key, raw in _PAIR.findall(task):
        try:
            value = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            value = raw
        out[key] = value
    if isinstance(patterns, Module):
        patterns = patterns.task_patterns
    if declared:
        for pattern in patterns or ():
            for k in _compiled(pattern).groupindex:
                if not k.startswith("_"):
                    out.setdefault(k, Unset(name=k))
    for pattern in patterns or ():
        m = _compiled(pattern).search(task)
        if m is None:
            continue
        out.update({k: v.strip() for k, v in m.groupdict().items() if v is not None and not k.startswith("_")})
    out.update(params or {})
    return out


@functools.lru_cache(maxsize=256)
def _compiled(pattern: str) -> re.Pattern:
    return re.compile(pattern)


@dataclass
class SopAnswer:
    call: str | None
    reason: str
    step: SopStep | None = None
    rule: str | None = None
    kind: str = "sop"  # sop | unexpected | idle


@dataclass
class _Seen:
    event: Event
    rule: CompiledRule | None
    variables: dict[str, Any] = field(default_factory=dict)


class SopProgram:
    """Plain automation for one module, read from its SOP and expected reactions."""

    def __init__(self, loaded: LoadedPlant, module_id: str) -> None:
        self.loaded = loaded
        self.module_id = module_id
        self.module: Module = loaded.plant.modules[module_id]
        self.matcher = RuleMatcher(loaded, module_id)
        self._idle_fn = next((f.name for f in self.module.functions if f.effect.type == "no_action"), None)

    def _effect_functions(self) -> dict[str, set[str]]:
        """Rule ref → the functions whose *immediate* effect it reports (the first outcome
        their effect declares: started, released, set...), for logs that miss call lines."""
        if not hasattr(self, "_effects_cache"):
            out: dict[str, set[str]] = {}
            for rule in self.module.events:
                t = rule.trigger
                if t.kind != "outcome":
                    continue
                fns = {
                    f.name
                    for f in self.module.functions
                    if (t.function is None or f.name == t.function)
                    and (t.component is None or f.effect.component == t.component)
                    and f.effect.type in EFFECTS
                    and EFFECTS.get(f.effect.type).outcomes[:1] == (t.outcome,)
                }
                if fns:
                    out[rule.id] = fns
            self._effects_cache = out
        return self._effects_cache

    def _progress(self, proc: Procedure, seen: list[_Seen]) -> int:
        """Index of the last step carried out: from call lines, or from the immediate effect
        of a call whose line the log lacks (real logs miss some)."""
        last_index = -1
        last_call: str | None = None
        effects = self._effect_functions()

        since: set[str] = set()  # the events since the last call line

        def fn_of(step: SopStep) -> str | None:
            return step.do.split("(", 1)[0].strip() if step.do else None

        def advance(name: str) -> None:
            nonlocal last_index
            later = [i for i, step in enumerate(proc.steps) if i > last_index and fn_of(step) == name]
            # A call again of the step just carried out, answering its own event once more (a
            # chattering sensor: the belts run again for the same parcel), is that step, not a
            # later step with the same call whose event has not come.
            if (
                last_index >= 0
                and fn_of(proc.steps[last_index]) == name
                and proc.steps[last_index].when in since
                and not any(proc.steps[i].when in since for i in later)
            ):
                return
            if later:
                last_index = next((i for i in later if proc.steps[i].when in since), later[0])

        for s in seen:
            if s.rule is None:
                continue
            if s.rule.rule.trigger.kind == "call":
                last_call = str(s.variables.get("call", "")).split("(", 1)[0].strip()
                advance(last_call)
                since = set()
                continue
            since.add(s.rule.ref)
            fns = effects.get(s.rule.ref, set())
            if fns and last_call not in fns:
                # The effect of a call that is not the last one logged: its line is missing.
                candidates = [
                    name for st in proc.steps[last_index + 1 :] if (name := fn_of(st)) is not None and name in fns
                ]
                if candidates:
                    advance(candidates[0])
                    last_call = candidates[0]
        return last_index

    def _outcome_key(self, ref: str | None):
        """What a rule reports the outcome of: (module, function or component, outcome, where),
        or None for a rule that reports no outcome."""
        if ref is None:
            return None
        owner, rid = ref.split(".", 1) if "." in ref else (self.module_id, ref)
        rule = self.loaded.plant.modules[owner].event_map.get(rid)
        if rule is None or rule.trigger.kind != "outcome":
            return None
        t = rule.trigger
        return owner, t.function or t.component, t.outcome, tuple(sorted((k, repr(v)) for k, v in t.where.items()))

    def _calls_subject(self, step: SopStep, key) -> bool:
        """Whether ``step`` calls the function (or a function acting on the component) whose
        outcome ``key`` names: a step after it answers the outcome of a new call."""
        if not step.do or key[0] != self.module_id:
            return False
        name = step.do.split("(", 1)[0].strip()
        fn = self.module.function_map.get(name)
        return fn is not None and key[1] in (fn.name, fn.effect.component)

    def _alternative(self, proc: Procedure, i: int, j: int) -> bool:
        """Steps ``i`` and ``j`` are branches of one call: they answer different outcomes of the
        same function (export verified / not verified), or the same outcome told apart by
        ``where:`` with no new call of that function between them (a robot that docks loaded
        and one that docks empty after one navigation; after two navigations they are steps
        in sequence)."""
        a, b = self._outcome_key(proc.steps[i].when), self._outcome_key(proc.steps[j].when)
        if a is None or b is None or a[:2] != b[:2] or a[2:] == b[2:]:
            return False
        if a[2] != b[2]:
            return True
        lo, hi = min(i, j), max(i, j)
        return not any(self._calls_subject(st, a) for st in proc.steps[lo:hi])

    @staticmethod
    def _finished(proc: Procedure, last_index: int) -> bool:
        """Whether the step at ``last_index`` leaves no step with a call to carry out."""
        return last_index >= 0 and not any(st.do for st in proc.steps[last_index + 1 :])

    def _next_steps(self, proc: Procedure, last_index: int) -> set[int]:
        """The steps that may answer now: the next one, and its branches (other outcomes of
        the same call, :meth:`_alternative`); a branch not taken is skipped."""
        nxt = last_index + 1
        while nxt < len(proc.steps) and any(self._alternative(proc, nxt, k) for k in range(nxt)):
            nxt += 1
        if nxt >= len(proc.steps):
            return set()
        return {nxt} | {i for i in range(nxt + 1, len(proc.steps)) if self._alternative(proc, nxt, i)}

    # --- reading the history --------------------------------------------------------
    def _read(self, history: list[Event]) -> list[_Seen]:
        seen = []
        cache = self.__dict__.setdefault("_match_cache", {})
        if len(cache) > 50_000:
            cache.clear()
        for e in history:
            key = e.text
            if key not in cache:
                cache[key] = self.matcher.match(e.text)
            got = cache[key]
            if got is None:
                seen.append(_Seen(e, None))
                continue
            rule, variables = got
            if e.data:  # structured data from the observer wins over text recovery
                data = plain(e.data)
                variables = {**variables, "data": {**variables.get("data", {}), **data.get("data", data)}}
            seen.append(_Seen(e, rule, variables))
        return seen

    def _procedure(self, task_text: str) -> Procedure | None:
        procs = self.module.sop
        if not procs:
            return None
        if len(procs) == 1 or not task_text:
            return procs[0]
        words = {w[:5] for w in re.findall(r"[a-z]+", task_text.lower()) if len(w) > 3}

        def score(p: Procedure) -> int:
            own = {w[:5] for w in re.findall(r"[a-z]+", f"{p.name} {p.title or ''}".lower()) if len(w) > 3}
            return len(words & own)

        return max(procs, key=score)

    def decide(self, history: list[Event]) -> SopAnswer:
        seen = self._read(history)
        # A second task starts the procedure over: what came before it was the first task's.
        # (The first task may arrive after its procedure began: a station can start on a
        # workpiece delivered before the manager assigns the task.)
        starts = [
            i for i, s in enumerate(seen) if s.rule is not None and s.rule.rule.trigger.kind in TASK_TRIGGER_KINDS
        ]
        if starts:
            first = starts[-1]
            while first > 0 and first - 1 in starts:
                first -= 1
            if any(i < first for i in starts):
                seen = seen[first:]
            elif first > 0:
                # Steps before the task that already carry its procedure to the end were the
                # previous task's: a history window that starts inside the previous workpiece's
                # steps (the sorter's last two calls for one parcel, then the order for the next).
                proc = self._procedure(str(seen[first].variables.get("task", "")))
                if proc is not None and self._finished(proc, self._progress(proc, seen[:first])):
                    seen = seen[first:]
        task_text, task_params = "", {}
        memory: dict[str, Any] = {}
        for s in seen:
            if s.rule is None:
                continue
            if s.rule.rule.trigger.kind in TASK_TRIGGER_KINDS:
                task_text = str(s.variables.get("task", task_text))
                task_params = plain(s.event.data.get("params", {})) if s.event.data else {}
            memory[s.rule.ref.split(".")[-1]] = s.variables.get("data", {})
        proc = self._procedure(task_text)
        last_index = self._progress(proc, seen) if proc is not None else -1
        # The events since the last call line: the newest one that a step (or a declared
        # fault reaction) answers is the one to act on (events that arrive together are
        # answered in one decision).
        last_call = max(
            (i for i, s in enumerate(seen) if s.rule is not None and s.rule.rule.trigger.kind == "call"), default=-1
        )
        fresh = [s for s in seen[last_call + 1 :] if s.rule is not None] or [
            s for s in seen if s.rule is not None and s.rule.rule.trigger.kind != "call"
        ][-1:]
        if not fresh:
            return self._idle("no recognised event to act on")
        window = self._next_steps(proc, last_index) if proc is not None else set()
        for s in reversed(fresh):
            context = {
                "task": task_variables(task_text, task_params, self.module, declared=True),
                "memory": memory,
                **s.variables,
            }
            context.setdefault("data", {})
            ref = s.rule.ref
            reaction = self.module.expected_reactions.get(ref)
            if reaction is not None:
                return self._render(
                    reaction,
                    context,
                    None,
                    ref,
                    "unexpected",
                    f"{s.event.text} The procedure does not cover this: alert.",
                )
            if proc is None:
                continue
            # Only the next step can answer (a conveyor that starts for the first leg must not
            # trigger the holder release of a later leg), or a step that answers another
            # outcome of the same function (export verified / not verified).
            chosen = next((st for i, st in enumerate(proc.steps) if st.when == ref and i in window), None)
            if chosen is not None:
                if chosen.do is None:
                    return SopAnswer(None, chosen.text, chosen, ref, "sop")
                reason = chosen.text
                if chosen.reason:
                    try:
                        reason = " ".join(_ENV.from_string(chosen.reason).render(**context).split())
                    except jinja2.UndefinedError:
                        pass  # the step's text, as without a reason template
                return self._render(chosen.do, context, chosen, ref, "sop", reason)
        return self._idle(f"no SOP step answers {fresh[-1].event.text!r}")

    def _render(
        self, template: str, context: dict, step: SopStep | None, ref: str, kind: str, reason: str
    ) -> SopAnswer:
        try:
            call = _ENV.from_string(template).render(**context)
        except jinja2.UndefinedError as exc:
            return SopAnswer(None, f"cannot fill {template!r}: {exc.message}", step, ref, kind)
        return SopAnswer(call, reason, step, ref, kind)

    def _idle(self, reason: str) -> SopAnswer:
        return SopAnswer(f"{self._idle_fn}()" if self._idle_fn else None, reason, None, None, "idle")


def task_call_templates(module: Module) -> dict[str, list[str]]:
    """Function name → the ``do`` templates of the module's SOP steps that call it, for the
    functions whose arguments the task alone fixes: every step that calls it takes its values
    from the task and nothing else (``{{ task.… }}``, no event data or memory), and no fault
    reaction calls it. (A robot's ``navigate_to`` goes to the requesting station, from the
    event, as well as to the task's destination: it is not one of them.)"""
    from jinja2 import meta

    steps: dict[str, list[str]] = {}
    for proc in module.sop:
        for step in proc.steps:
            if step.do:
                steps.setdefault(step.do.split("(", 1)[0].strip(), []).append(step.do)
    reactions = {r.split("(", 1)[0].strip() for r in module.expected_reactions.values() if r}
    out: dict[str, list[str]] = {}
    for name, templates in steps.items():
        names = [meta.find_undeclared_variables(_ENV.parse(t)) for t in templates]
        if name not in reactions and all(n == {"task"} for n in names):
            out[name] = templates
    return out


def render_task_call(template: str, task_text: str, module: Module | None = None) -> str | None:
    """The call a task-taking ``do`` template gives for ``task_text`` (read with ``module``'s
    task patterns); None if the task does not fill it (a variable it lacks)."""
    try:
        return _ENV.from_string(template).render(task=task_variables(task_text, patterns=module, declared=True))
    except jinja2.UndefinedError:
        return None
