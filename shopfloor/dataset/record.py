"""Record test cases by operating the plant by hand, as in the paper.

The twin and the observer run in lockstep; a person (or a script) types commands:

    <module> <call>  [# reason]       run a call as that module's operator; ``!`` before the
                                      reason marks the case unexpected: ``# !holder stuck``
    wait <seconds>                    let the plant run
    until <text>                      let the plant run until an event containing <text>
    task <module> <text>              assign a task (as the manager would)
    log [n]                           print the last n events
    describe <text>                   describe the task (stored in every case's tags)
    help | quit

Every call becomes a test case whose point is the log the module's operator would have
seen at that moment (its subscription), split into history and the new events since its
last call. Function names and arguments complete with Tab in an interactive console.
"""

from __future__ import annotations

import re
import uuid
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from shopfloor.bus.payloads import Clock, TaskAssignment
from shopfloor.dataset.model import TestCase, TestPoint, split_new_events
from shopfloor.events import Event, subscribed
from shopfloor.plant.loader import LoadedPlant

HELP = __doc__.split("\n\n")[2]


@dataclass
class Recorder:
    loaded: LoadedPlant
    scenario: object | None = None
    seed: int = 0
    out: Callable[[str], object] = print
    cases: list[TestCase] = field(default_factory=list)
    description: str = ""

    def __post_init__(self) -> None:
        from services.observer import Observer
        from services.twin_mujoco import Twin

        self.plant = self.loaded.plant
        self.twin = Twin(self.loaded, self.scenario, seed=self.seed)
        self.observer = Observer(self.loaded)
        self.events: list[Event] = []
        self._operator = {ag.module: (aid, ag) for aid, ag in self.plant.agents.items() if ag.role == "operator"}
        self._feed(self.twin.drain())

    def _feed(self, *items) -> list[Event]:
        new = self.observer.feed(*items)
        self.events.extend(new)
        for e in new:
            self.out(e.line())
        return new

    def _run(self, seconds: float, until: str | None = None) -> None:
        end = self.twin.now + seconds
        while self.twin.now < end:
            new = self._feed(self.twin.step(0.1), Clock(t=self.twin.now, mode="lockstep"))
            if until and any(until.lower() in e.text.lower() for e in new):
                return

    def seen_by(self, module_id: str) -> list[Event]:
        aid, agent = self._operator.get(module_id, (None, None))
        name = self.plant.modules[module_id].name
        if agent is None:
            return [e for e in self.events if e.scope == name]
        return [e for e in self.events if subscribed(agent.subscription, e, own_scope=name)][-agent.history :]

    def call(self, module_id: str, call: str, reason: str = "") -> str:
        if module_id not in self.plant.modules:
            from shopfloor.registry import did_you_mean

            return f"unknown module {module_id!r}.{did_you_mean(module_id, list(self.plant.modules))}"
        unexpected = reason.startswith("!")
        reason = reason.lstrip("!").strip()
        module = self.plant.modules[module_id]
        history, new = split_new_events(self.seen_by(module_id), module)
        reply = self.twin.execute(call, module_id, uuid.uuid4().hex, agent=self._operator.get(module_id, (None,))[0])
        if not reply.accepted:
            return f"rejected: {reply.message}"
        if new:
            self.cases.append(
                TestCase(
                    id=f"rec-{len(self.cases):03d}",
                    point=TestPoint(
                        module=module_id, agent=self._operator.get(module_id, (None,))[0], history=history, new=new
                    ),
                    expected=reply.canonical,
                    reason=reason,
                    type="unexpected" if unexpected else "sop",
                    tags={"station": module.name, "source": "record"},
                )
            )
        self._feed(self.twin.drain())
        return f"accepted: {reply.canonical}"

    def command(self, line: str) -> str | None:
        """Run one console line; return a message, or None to quit."""
        line = line.strip()
        if not line or line.startswith("#"):
            return ""
        head, _, rest = line.partition(" ")
        if head in ("quit", "exit"):
            return None
        if head == "help":
            return HELP
        if head == "wait":
            try:
                self._run(float(rest))
            except ValueError:
                return "usage: wait <seconds>"
            return ""
        if head == "until":
            self._run(600.0, until=rest.strip())
            return ""
        if head == "describe":
            self.description = rest.strip()
            return ""
        if head == "log":
            n = int(rest) if rest.strip().isdigit() else 20
            return "\n".join(e.line() for e in self.events[-n:])
        if head == "task":
            mid, _, text = rest.partition(" ")
            if mid not in self.plant.modules:
                return f"unknown module {mid!r}"
            task = TaskAssignment(order_id="record", task_id=uuid.uuid4().hex[:8], module=mid, task=text.strip())
            self.twin.set_task(mid, task.task)
            self._feed(task)
            return ""
        call, _, reason = rest.partition("#")
        return self.call(head, call.strip(), reason.strip())

    def run_script(self, lines: Iterable[str]) -> list[TestCase]:
        for line in lines:
            msg = self.command(line)
            if msg is None:
                break
            if msg:
                self.out(msg)
        return self.finish()

    def finish(self) -> list[TestCase]:
        if self.description:
            for c in self.cases:
                c.tags["description"] = self.description
        return self.cases

    # --- interactive console ------------------------------------------------------------
    def completions(self, text: str, line: str) -> list[str]:
        words = line.split()
        if len(words) <= 1 and not line.endswith(" "):
            return [
                w
                for w in list(self.plant.modules) + ["wait", "until", "task", "log", "describe", "help", "quit"]
                if w.startswith(text)
            ]
        mid = words[0]
        if mid in self.plant.modules:
            fns = self.plant.modules[mid].functions
            opts = [f"{f.name}(" for f in fns]
            m = re.match(r"^\s*\S+\s+(\w+)\(", line)
            if m and m.group(1) in self.plant.modules[mid].function_map:
                fn = self.plant.modules[mid].function_map[m.group(1)]
                opts = [repr(v) for p in fn.params for v in (p.enum or p.typical or [])]
            return [o for o in opts if o.startswith(text)]
        return []

    def console(self) -> list[TestCase]:  # pragma: no cover - interactive
        try:
            import readline

            def complete(text, state):
                opts = self.completions(text, readline.get_line_buffer())
                return opts[state] if state < len(opts) else None

            readline.set_completer(complete)
            readline.set_completer_delims(" ,")
            readline.parse_and_bind("tab: complete")
        except ImportError:
            pass
        self.out("Shopfloor recorder. Type help for commands; Tab completes modules, functions, values.")
        while True:
            try:
                line = input("record> ")
            except EOFError:
                break
            msg = self.command(line)
            if msg is None:
                break
            if msg:
                self.out(msg)
        if not self.description:
            try:
                self.description = input("Describe the task you carried out: ").strip()
            except EOFError:
                pass
        return self.finish()


def parse_script(text: str) -> list[str]:
    return [ln for ln in text.splitlines()]


__all__ = ["Recorder", "parse_script"]
