"""Procedurally generated plants: topologies composed from the component kinds the twin runs,
with names, numbers and an SOP drawn from a seed.

A family is a topology with parameters; :func:`generate_plant` draws one plant of a family
(its domain vocabulary, component ids, function names, belt lengths and speeds, stations,
machine parameters and the values the SOP gives them), writes the SOP from the topology
(one procedure per module, every step's text stating the number or the choice its ``do:``
makes), the agents, a planning example, a default scenario and a generator spec for
``shopfloor dataset generate``. A model trained on such plants is right only if it reads the
SOP and the function list of the prompt it is given.

Families (all on belts that run all the time, with stops that hold each object at a
station, as ``plants/bottling.yaml``; an indexed belt driven by a run function where an
object only has to be carried on):

- ``line``: one module: an entry stop, 1-3 stations each a stop with a process machine
  (1-2 drawn parameters) or, at the last one, a check; the main belt feeds a driven
  outfeed belt (its run time in the SOP). A failed check is an unexpected event (alert).
- ``divert``: one module: an entry stop, 0-1 process stations, a check stop (optionally an
  RFID read before the check), a switch that sends the object on or into a driven reject
  lane; the branches of the check set the switch.
- ``sort``: as ``divert`` without a check machine: the tag read at the last stop is compared
  with the condition the order names (``task_patterns`` read it from the task), which sets the
  switch (the task-conditional step of a sorting line).
- ``cell``: two modules: a process line (entry stop, 1-2 stations) whose belt feeds a pick
  cell (a pick stop, a robot arm, a shelf storage: a pallet, a rack, a tray...); the pick
  cell's task starts with the line's (``task_start: with_previous``).

Every generated plant is checked before it is returned: it loads (:func:`load_plant`) and its
default scenario completes with the SOP teacher on the twin (``check=True``); a draw that
fails is drawn again from a derived seed, and the seeds tried are recorded.
"""

from __future__ import annotations

import functools
import math
import os
import random
import re
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

#: The repository's prompt templates, which generated plants use.
PROMPTS_DIR = Path(__file__).resolve().parent.parent.parent / "prompts"

#: How many derived seeds :func:`generate_plant` tries before it gives up.
MAX_ATTEMPTS = 6


# --- vocabulary ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class ParamDraw:
    """A machine parameter: its name, type, range (or enum), and how the SOP says it."""

    name: str
    type: str  # int | string
    lo: int = 0
    hi: int = 0
    step: int = 1
    enum: tuple[str, ...] = ()
    unit: str = ""
    phrase: str = "{v}"  # the SOP's words for the value, e.g. "with {v} g"
    description: str = ""

    def values(self) -> list[Any]:
        return list(self.enum) if self.enum else list(range(self.lo, self.hi + 1, self.step))


@dataclass(frozen=True)
class MachineDraw:
    noun: str  # filler
    process: str  # filling
    verb: str  # fill (function names: fill_jar)
    place: str  # dosing (the stop's name: dosing stop)
    params: tuple[ParamDraw, ...]
    action: str  # the SOP's words: "fill it"


@dataclass(frozen=True)
class CheckDraw:
    noun: str  # seal tester
    process: str  # seal_check
    place: str  # test
    what: str  # "the seal check"


@dataclass(frozen=True)
class Domain:
    item: str
    items: str
    shape: str
    products: tuple[str, ...]
    machines: tuple[MachineDraw, ...]
    checks: tuple[CheckDraw, ...]
    storage: tuple[str, ...]  # what a pick cell stacks onto: pallet, rack...


def _p(name, lo, hi, step, unit, phrase, description) -> ParamDraw:
    return ParamDraw(name, "int", lo, hi, step, (), unit, phrase, description)


def _e(name, values, phrase, description) -> ParamDraw:
    return ParamDraw(name, "string", enum=tuple(values), phrase=phrase, description=description)


DOMAINS: tuple[Domain, ...] = (
    Domain(
        "jar",
        "jars",
        "cylinder",
        ("plum jam", "forest honey", "pickled beets", "apricot jam", "grain mustard", "tomato sauce"),
        (
            MachineDraw(
                "doser",
                "dosing",
                "dose",
                "dosing",
                (_p("fill_g", 150, 900, 50, "g", "with {v} g", "Mass to dose in grams."),),
                "dose it",
            ),
            MachineDraw(
                "lidder",
                "lidding",
                "close",
                "lid",
                (_p("torque_ncm", 60, 240, 10, "Ncm", "at {v} Ncm", "Closing torque in newton centimetres."),),
                "close its lid",
            ),
            MachineDraw(
                "labeller",
                "labelling",
                "label",
                "label",
                (_e("side", ("front", "back", "wrap"), "on the {v} side", "Where the label goes."),),
                "label it",
            ),
            MachineDraw(
                "pasteuriser",
                "pasteurising",
                "heat",
                "heat",
                (
                    _p("temp_c", 70, 95, 1, "degrees C", "to {v} degrees C", "Core temperature in degrees Celsius."),
                    _p("hold_s", 10, 60, 5, "s", "for {v} s", "Holding time in seconds."),
                ),
                "heat it",
            ),
        ),
        (
            CheckDraw("seal tester", "seal_check", "seal test", "the seal test"),
            CheckDraw("level camera", "level_check", "level check", "the level check"),
        ),
        ("tray", "crate"),
    ),
    Domain(
        "casting",
        "castings",
        "cube",
        ("pump housing", "valve body", "gear cover", "motor bracket", "brake caliper"),
        (
            MachineDraw(
                "deburrer",
                "deburring",
                "deburr",
                "deburr",
                (_e("grit", ("60", "80", "120", "180", "240"), "with grit {v}", "Abrasive grit."),),
                "deburr it",
            ),
            MachineDraw(
                "drill press",
                "drilling",
                "drill",
                "drill",
                (
                    _p("depth_mm", 5, 40, 1, "mm", "{v} mm deep", "Hole depth in millimetres."),
                    _p("holes", 1, 6, 1, "holes", "with {v} holes", "Number of holes."),
                ),
                "drill it",
            ),
            MachineDraw(
                "blaster",
                "blasting",
                "blast",
                "blast",
                (_p("pressure_bar", 3, 8, 1, "bar", "at {v} bar", "Blasting pressure in bar."),),
                "shot-blast it",
            ),
            MachineDraw(
                "quench tank",
                "quenching",
                "quench",
                "quench",
                (
                    _p(
                        "temp_c",
                        400,
                        900,
                        50,
                        "degrees C",
                        "from {v} degrees C",
                        "Start temperature in degrees Celsius.",
                    ),
                ),
                "quench it",
            ),
        ),
        (
            CheckDraw("x-ray cabinet", "xray_check", "x-ray", "the x-ray check"),
            CheckDraw("gauge head", "gauge_check", "gauge", "the gauge check"),
        ),
        ("rack", "pallet"),
    ),
    Domain(
        "board",
        "boards",
        "box",
        ("controller board", "sensor board", "power board", "LED driver", "radio module"),
        (
            MachineDraw(
                "paste printer",
                "printing",
                "print",
                "print",
                (_p("paste_um", 80, 200, 10, "um", "with {v} um of paste", "Paste thickness in micrometres."),),
                "print paste on it",
            ),
            MachineDraw(
                "reflow oven",
                "reflow",
                "reflow",
                "oven",
                (_p("peak_c", 225, 255, 5, "degrees C", "at a peak of {v} degrees C", "Peak temperature."),),
                "reflow it",
            ),
            MachineDraw(
                "coater",
                "coating",
                "coat",
                "coat",
                (_p("layers", 1, 4, 1, "layers", "with {v} layers", "Number of coating layers."),),
                "coat it",
            ),
            MachineDraw(
                "flasher",
                "flashing",
                "flash",
                "flash",
                (_e("firmware", ("v2", "v3", "v4", "v5"), "with firmware {v}", "Firmware release to write."),),
                "flash it",
            ),
        ),
        (
            CheckDraw("optical tester", "optical_check", "optical test", "the optical test"),
            CheckDraw("probe tester", "probe_check", "probe test", "the probe test"),
        ),
        ("magazine", "tray"),
    ),
    Domain(
        "crate",
        "crates",
        "box",
        ("apples", "pears", "cabbages", "potatoes", "onions", "carrots"),
        (
            MachineDraw(
                "wrapper",
                "wrapping",
                "wrap",
                "wrap",
                (_p("turns", 2, 8, 1, "turns", "with {v} turns of film", "Turns of stretch film."),),
                "wrap it",
            ),
            MachineDraw(
                "strapper",
                "strapping",
                "strap",
                "strap",
                (_p("straps", 1, 4, 1, "straps", "with {v} straps", "Number of straps."),),
                "strap it",
            ),
            MachineDraw(
                "tag printer",
                "tagging",
                "tag",
                "tag",
                (_e("zone", ("north", "south", "east", "west"), "for zone {v}", "Delivery zone printed on the tag."),),
                "tag it",
            ),
        ),
        (
            CheckDraw("scale", "weight_check", "weighing", "the weight check"),
            CheckDraw("scanner", "scan_check", "scan", "the scan check"),
        ),
        ("pallet", "rack"),
    ),
    Domain(
        "panel",
        "panels",
        "box",
        ("oak panel", "birch panel", "pine shelf", "ash door", "walnut lid"),
        (
            MachineDraw(
                "sander",
                "sanding",
                "sand",
                "sanding",
                (_e("grit", ("100", "150", "220", "320"), "with grit {v}", "Sandpaper grit."),),
                "sand it",
            ),
            MachineDraw(
                "router",
                "routing",
                "rout",
                "router",
                (_p("depth_mm", 2, 12, 1, "mm", "{v} mm deep", "Groove depth in millimetres."),),
                "rout its groove",
            ),
            MachineDraw(
                "sprayer",
                "spraying",
                "spray",
                "spray",
                (
                    _e("finish", ("matt", "satin", "gloss"), "with a {v} finish", "Lacquer finish."),
                    _p("coats", 1, 3, 1, "coats", "in {v} coats", "Number of coats."),
                ),
                "spray it",
            ),
        ),
        (
            CheckDraw("moisture meter", "moisture_check", "moisture test", "the moisture test"),
            CheckDraw("flatness gauge", "flatness_check", "flatness gauge", "the flatness check"),
        ),
        ("rack", "cart"),
    ),
)

_SENSOR_PREFIXES = ("PS", "LS", "IR", "OS", "DS", "XS", "SN", "EY", "LB", "PR")
_HOLDER_STYLES = ("{place}_stop", "stop_{letter}", "Q{n}", "K{n}", "{place}_hold", "T{n}")
_BELT_STYLES = ("{role}_belt", "belt_{letter}", "conv_{n}", "{role}_conveyor", "B{n}", "{role}_track")
_MACHINE_STYLES = ("{noun}", "{noun}_{n}", "M{n}", "U{n}")
_RELEASE_STYLES = ("open_{h}", "release_{h}", "lower_{h}", "{h}_open", "drop_{h}")
_RUN_STYLES = ("run_{b}", "drive_{b}", "{b}_run", "start_{b}", "move_{b}")
_MACHINE_FN_STYLES = ("{verb}_{item}", "{verb}", "start_{m}", "{m}_cycle", "{verb}_{item}_now")
_CHECK_FN_STYLES = ("check_{item}", "inspect_{item}", "test_{item}", "{c}_test", "verify_{item}")
_SWITCH_FN_STYLES = ("set_{s}", "switch_{s}", "{s}_set", "route_{item}", "throw_{s}")
_ALERT_NAMES = (
    "notify_supervisor",
    "page_technician",
    "raise_alarm",
    "alert_shift_lead",
    "signal_fault",
    "report_problem",
    "summon_maintenance",
    "call_line_lead",
    "flag_issue",
)
_IDLE_NAMES = (
    "hold_on",
    "idle",
    "do_nothing",
    "keep_waiting",
    "pause",
    "no_op",
    "standby",
    "nothing_to_do",
    "sit_tight",
)
_STOP_NAMES = ("halt_line", "stop_everything", "freeze_cell", "abort_all", "kill_motion", "hard_stop", "halt_all")
_SWITCH_VALUES = (
    ("eject", "keep"),
    ("out", "through"),
    ("scrap", "accept"),
    ("bin", "go"),
    ("drop", "onward"),
    ("aside", "straight"),
)
#: Where a ``sort`` plant reads the tag, and the conditions a tag can name (the order names one
#: to reject; the others and "ok" pass).
_TAG_PLACES = ("reading", "tag", "scan", "id_check", "label")
_CONDITIONS = ("damaged", "cracked", "dented", "leaking", "expired", "mislabeled", "wet", "scratched")
#: The SOP's words for the task-conditional step ({sw}, {d}: divert value, {p}: pass value), each
#: with the reason the SOP program gives: it writes the job's condition and the tag side by side
#: before it decides ({m}: the match test), so the decision rests on two texts next to each other.
_CRITERION_TEXTS = (
    (
        "When the tag is read, set the {sw} to {d} if the tag says the condition the job rejects, otherwise to {p}.",
        "The job rejects '{{{{ task.criterion }}}}'; the tag reads '{{{{ data.info }}}}': "
        "{{{{ 'a match, so {d}' if {m} else 'no match, so {p}' }}}}.",
    ),
    (
        "When the tag is read: if it names the job's reject condition, set the {sw} to {d}; if not, set it to {p}.",
        "Reject condition '{{{{ task.criterion }}}}', tag '{{{{ data.info }}}}': "
        "{{{{ 'it names it, set the {sw} to {d}' if {m} else 'it does not, set the {sw} to {p}' }}}}.",
    ),
    (
        "When the tag is read, compare it with the job: set the {sw} to {d} if it shows the condition to reject, else to {p}.",
        "Condition to reject: '{{{{ task.criterion }}}}'. Tag: '{{{{ data.info }}}}'. "
        "{{{{ 'It shows it: {d}' if {m} else 'It does not: {p}' }}}}.",
    ),
    # The pass value named first: a model that sets the value the step names first (what
    # benchmarks/choice_probe.py found the generalists do) is wrong on half the parcels.
    (
        "When the tag is read, set the {sw} to {p}, or to {d} if the tag says the condition the job rejects.",
        "The job rejects '{{{{ task.criterion }}}}'; the tag reads '{{{{ data.info }}}}': "
        "{{{{ 'a match, so {d}' if {m} else 'no match, so {p}' }}}}.",
    ),
    (
        "When the tag is read: set the {sw} to {p} unless it names the job's reject condition; then set it to {d}.",
        "Reject condition '{{{{ task.criterion }}}}', tag '{{{{ data.info }}}}': "
        "{{{{ 'it names it, set the {sw} to {d}' if {m} else 'it does not, set the {sw} to {p}' }}}}.",
    ),
    (
        "When the tag is read, compare it with the job: set the {sw} to {p} if it does not show the condition to "
        "reject, else to {d}.",
        "Condition to reject: '{{{{ task.criterion }}}}'. Tag: '{{{{ data.info }}}}'. "
        "{{{{ 'It shows it: {d}' if {m} else 'It does not: {p}' }}}}.",
    ),
)
_CRITERION_PHRASES = (
    "rejecting it if its tag says",
    "sending it to the reject lane if its tag says",
    "taking it out if its tag reads",
)
_SWITCH_NOUNS = ("pusher", "flipper", "paddle", "kicker", "diverter_arm", "gate_arm", "sweeper")
_ENTRY_PLACES = ("intake", "inlet", "queue", "lead_in", "infeed", "buffer")
_LINE_WORDS = ("Line", "Cell", "Bay", "Lane", "Row", "Unit")
_SCOPES = ("Plant Control", "Shift Desk", "Dispatch Desk", "Production Control", "Line Office", "Control Room")
_PICK_POSITIONS = ("pick_point", "take_off", "grip_zone", "handover", "pick_spot", "end_stop")
_ROW_LETTERS = ("P", "R", "T", "K", "M", "W", "Z")
_SENSOR_TEXTS = (
    "{sid} sees a {{{{ object }}}} at the {place}.",
    "{sid}: a {{{{ object }}}} is at the {place}.",
    "A {{{{ object }}}} reaches the {place} ({sid}).",
)
_CLOCKS = ("06:00:00", "07:30:00", "08:00:00", "13:45:00", "22:00:00", "05:15:00")


def _ident(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")


def _human(text: str) -> str:
    return text.replace("_", " ")


NUMBER_WORDS = ("zero", "one", "two", "three", "four", "five", "six")


# --- the draw ------------------------------------------------------------------------------------


class _Names:
    """One plant's naming style and the ids it has used."""

    def __init__(self, rng: random.Random) -> None:
        self.rng = rng
        self.used: set[str] = set()
        self.sensor_prefix = rng.choice(_SENSOR_PREFIXES)
        self.sensor_n = rng.randrange(10, 80)
        self.holder_style = rng.choice(_HOLDER_STYLES)
        self.belt_style = rng.choice(_BELT_STYLES)
        self.machine_style = rng.choice(_MACHINE_STYLES)
        self.release_style = rng.choice(_RELEASE_STYLES)
        self.run_style = rng.choice(_RUN_STYLES)
        self.machine_fn_style = rng.choice(_MACHINE_FN_STYLES)
        self.check_fn_style = rng.choice(_CHECK_FN_STYLES)
        self.switch_fn_style = rng.choice(_SWITCH_FN_STYLES)
        self.n = rng.randrange(10, 60)
        self.letters = iter("abcdefghjkmnpqrstuvwxyz"[rng.randrange(0, 6) :])
        self.sensor_text = rng.choice(_SENSOR_TEXTS)

    def unique(self, name: str) -> str:
        base, k = name, 2
        while name in self.used:
            name = f"{base}{k}"
            k += 1
        self.used.add(name)
        return name

    def number(self) -> int:
        self.n += self.rng.randrange(1, 4)
        return self.n

    def sensor(self) -> str:
        self.sensor_n += 1
        return self.unique(f"{self.sensor_prefix}{self.sensor_n}")

    def holder(self, place: str) -> str:
        return self.unique(self.holder_style.format(place=_ident(place), letter=next(self.letters), n=self.number()))

    def belt(self, role: str) -> str:
        return self.unique(self.belt_style.format(role=_ident(role), letter=next(self.letters), n=self.number()))

    def machine(self, noun: str) -> str:
        return self.unique(self.machine_style.format(noun=_ident(noun), n=self.number()))

    def fn(self, style: str, **kw: str) -> str:
        return self.unique(_ident(style.format(**kw)))


@dataclass
class _Module:
    """One module under construction."""

    mid: str
    name: str
    role: str
    capability: str
    item: str
    alert: str
    components: list[dict] = field(default_factory=list)
    functions: list[dict] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)
    steps: list[dict] = field(default_factory=list)
    reactions: dict[str, str] = field(default_factory=dict)
    done: list[str] = field(default_factory=list)
    interlocks: list[dict] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)
    #: For the generator spec: fault templates that apply to this module's parts.
    faults: list[dict] = field(default_factory=list)

    def event(self, rid: str, trigger: dict, text: str, **kw: Any) -> str:
        self.events.append({"id": rid, "trigger": trigger, "text": text, **kw})
        return rid

    def react(self, rid: str, reason: str) -> None:
        self.reactions[rid] = f"{self.alert}('{reason}')"

    def step(self, when: str, do: str | None, text: str, reason: str | None = None) -> None:
        st: dict[str, Any] = {"when": when}
        if do is not None:
            st["do"] = do
        st["text"] = text
        if reason is not None:
            st["reason"] = reason
        self.steps.append(st)


class _Builder:
    """Draws the parts of a plant and writes their functions, rules and SOP steps."""

    def __init__(self, family: str, seed: int, prechecks: float = 0.0) -> None:
        self.family = family
        self.seed = seed
        self.rng = random.Random(f"procgen/{family}/{seed}")
        # Pre-checks draw from their own stream, so a plant drawn without them is the same
        # plant it always was.
        self.prechecks = prechecks
        self.pre_rng = random.Random(f"procgen/{family}/{seed}/prechecks")
        rng = self.rng
        self.names = _Names(rng)
        self.domain = rng.choice(DOMAINS)
        self.alert = self.names.unique(rng.choice(_ALERT_NAMES))
        self.idle = self.names.unique(rng.choice(_IDLE_NAMES))
        self.stop = self.names.unique(rng.choice(_STOP_NAMES))
        self.scope = rng.choice(_SCOPES)
        self.timeout = rng.choice((90, 120, 150))
        self.products = rng.sample(self.domain.products, k=min(4, len(self.domain.products)))
        self.speed = rng.choice((0.08, 0.1, 0.12, 0.15))
        self.spacing = rng.choice((0.25, 0.3, 0.35))
        self.modules: list[_Module] = []
        self.machines_left = list(self.domain.machines)
        rng.shuffle(self.machines_left)

    # --- common parts -----------------------------------------------------------------
    def module(self, label: str, role: str, capability: str) -> _Module:
        item = self.domain.item
        name = f"{label} {self.rng.choice(_LINE_WORDS)}"
        while any(m.name == name for m in self.modules):
            name = f"{label} {self.rng.choice(_LINE_WORDS)}"
        m = _Module(_ident(name).lower(), name, role, capability, item, self.alert)
        self.modules.append(m)
        return m

    def common(self, m: _Module) -> None:
        """Job events, the call line, the alert, stop and idle functions, power and timeout rules."""
        m.functions += [
            {
                "name": self.alert,
                "description": self.rng.choice(
                    ("Tell a person about a problem that needs help.", "Ask a human for help with a problem.")
                ),
                "params": [
                    {"name": "reason", "type": "string", "free_text": True, "description": "What is wrong, briefly."}
                ],
                "examples": [f"{self.alert}('{self.rng.choice(('belt jammed', 'stop stuck', 'machine fault'))}')"],
                "effect": {"type": "alert"},
            },
            {
                "name": self.stop,
                "description": "Stop every motion of the module at once.",
                "effect": {"type": "emergency_stop"},
            },
            {
                "name": self.idle,
                "description": self.rng.choice(
                    (
                        "Nothing to do now (an object is on its way, a machine is busy).",
                        "Do nothing for now: wait for the next event.",
                    )
                ),
                "effect": {"type": "no_action"},
            },
        ]
        m.event(
            "job_for",
            {"kind": "task_assigned"},
            "Job for {{ module }}: {{ task }}.",
            source="Manager",
            level="planning",
            scopes=[self.scope],
        )
        m.event(
            "job_in",
            {"kind": "task_assigned"},
            self.rng.choice(("New job: {{ task }}.", "Job: {{ task }}.")),
            source="Manager",
            level="planning",
        )
        m.event(
            "call_made",
            {"kind": "call"},
            self.rng.choice(("{{ module }} issues {{ call }}.", "{{ module }} calls {{ call }}.")),
            source="Operator",
        )
        m.event(
            "alerted",
            {"kind": "outcome", "function": self.alert, "outcome": "sent"},
            "Help is called: {{ data.reason }}.",
            source="Operator",
        )
        m.event(
            "halted",
            {"kind": "outcome", "function": self.stop, "outcome": "stopped"},
            "{{ module }} is stopped.",
            source="Operator",
        )
        m.event("power_lost", {"kind": "fault", "fault": "electrical"}, "{{ module }} has lost power.")
        m.react("power_lost", "power lost")
        m.event("stalled", {"kind": "timeout", "after": self.timeout}, f"No progress for {self.timeout} seconds.")
        m.react("stalled", "no progress")
        m.faults.append({"fault": "electrical", "module": m.mid, "t": "{{ arrival + power_cut }}"})

    def sensor(
        self, m: _Module, belt: str, at: float, place: str, rid: str, range_m: float | None = None
    ) -> tuple[str, str]:
        sid = self.names.sensor()
        comp: dict[str, Any] = {"kind": "proximity_sensor", "id": sid, "conveyor": belt, "at": round(at, 3)}
        if range_m is not None:
            comp["range"] = range_m
        comp["description"] = f"{sid} sees a {m.item} at the {_human(place)}."
        m.components.append(comp)
        text = self.names.sensor_text.format(sid=sid, place=_human(place))
        m.event(rid, {"kind": "rising", "component": sid}, text)
        m.faults.append({"fault": "sensor_dead", "module": m.mid, "component": sid})
        return sid, text.replace("{{ object }}", m.item)

    def stop_at(self, m: _Module, belt: str, at: float, place: str) -> dict[str, str]:
        """A stop (holder) with a sensor at it and its release function; returns the names."""
        hid = self.names.holder(place)
        release = round(self.rng.choice((1.5, 2.0, 2.5)), 1)
        m.components.append(
            {
                "kind": "holder",
                "id": hid,
                "conveyor": belt,
                "at": round(at, 3),
                "release_time": release,
                "description": f"The {_human(place)} stop {hid} holds each {m.item} until it is opened.",
            }
        )
        fn = self.names.fn(self.names.release_style, h=hid)
        m.functions.append(
            {
                "name": fn,
                "description": f"Open the {_human(place)} stop for {release:g} seconds to let the {m.item} go on.",
                "effect": {"type": "holder_release", "component": hid},
            }
        )
        pid = _ident(place).lower()
        opened = m.event(f"{pid}_open", {"kind": "outcome", "component": hid, "outcome": "released"}, f"{hid} is open.")
        stuck = m.event(
            f"{pid}_stuck", {"kind": "outcome", "component": hid, "outcome": "failed"}, f"{hid} does not open."
        )
        m.react(stuck, f"{_human(place)} stop stuck")
        m.faults.append(
            {"fault": "holder_stuck", "module": m.mid, "component": hid, "on_call": {"function": fn, "n": 1}}
        )
        sid, _ = self.sensor(m, belt, at, f"{_human(place)} stop", f"at_{pid}")
        return {"holder": hid, "fn": fn, "opened": opened, "at": f"at_{pid}", "sensor": sid, "place": _human(place)}

    def machine_station(self, m: _Module, belt: str, at: float) -> None:
        """A stop with a process machine: at the stop, run it with drawn values; when done, open the stop."""
        md = self.machines_left.pop() if self.machines_left else self.rng.choice(self.domain.machines)
        st = self.stop_at(m, belt, at, md.place)
        mid = self.names.machine(md.noun)
        duration = self.rng.choice((2.0, 3.0, 4.0, 5.0))
        m.components.append(
            {
                "kind": "process_machine",
                "id": mid,
                "process": md.process,
                "holder": st["holder"],
                "position": [round(at, 3), self.rng.choice((0.15, -0.15))],
                "duration": duration,
                "description": f"The {md.noun} ({md.process}) works on the {m.item} at {st['holder']}.",
            }
        )
        fn = self.names.fn(self.names.machine_fn_style, verb=md.verb, item=m.item, m=mid)
        params, args, words = [], [], []
        for p in md.params:
            vals = p.values()
            value = self.rng.choice(vals)
            other = self.rng.choice([v for v in vals if v != value] or vals)
            spec: dict[str, Any] = {"name": p.name, "type": p.type, "description": p.description}
            if p.enum:
                spec["enum"] = list(p.enum)
                args.append(f"'{value}'")
            else:
                spec.update({"min": p.lo, "max": p.hi, "typical": [other]})
                args.append(str(value))
            params.append(spec)
            words.append(p.phrase.format(v=value))
        example_args = ", ".join(f"'{prm['enum'][0]}'" if "enum" in prm else str(prm["typical"][0]) for prm in params)
        m.functions.append(
            {
                "name": fn,
                "description": f"Let the {md.noun} {md.verb} the {m.item} at {st['holder']}.",
                "params": params,
                "examples": [f"{fn}({example_args})"],
                "effect": {"type": "machine_run", "component": mid},
                "stamps": [{"result": md.process, "params": [p.name for p in md.params]}],
            }
        )
        pid = _ident(md.place).lower()
        data = " ".join(f"{{{{ data.{p.name} }}}}" for p in md.params)
        started = m.event(
            f"{pid}_started",
            {"kind": "outcome", "function": fn, "outcome": "started"},
            f"The {md.noun} starts ({data}).",
        )
        finished = m.event(
            f"{pid}_done", {"kind": "outcome", "function": fn, "outcome": "finished"}, f"The {md.noun} is done."
        )
        failed = m.event(
            f"{pid}_failed", {"kind": "outcome", "function": fn, "outcome": "failed"}, f"The {md.noun} failed."
        )
        del started
        m.react(failed, f"{md.noun} failure")
        m.faults.append({"fault": "machine_fail", "module": m.mid, "component": mid, "t": 0})
        sensor = st["sensor"]
        run = f"{fn}({', '.join(args)})"
        action = f"{md.action} {' and '.join(words)}."
        if self.prechecks and self.pre_rng.random() < self.prechecks:
            ready = self.prechecked(m, mid, md.noun, pid, st, sensor)
            m.step(ready, run, f"When the {md.noun} is ready, {action}")
        else:
            m.step(st["at"], run, f"When {sensor} sees the {m.item} at the {st['place']} stop, {action}")
        m.step(finished, f"{st['fn']}()", f"When the {md.noun} is done, open {st['holder']}.")

    def prechecked(self, m: _Module, mid: str, noun: str, pid: str, st: dict, sensor: str) -> str:
        """The lab's chain before a machine runs: verify the object may be processed, then ask
        whether the machine is ready (two queries that commute: the mutator's ``reorder`` can
        swap them). Writes both functions, their outcome events and the two SOP steps; returns
        the event the machine's run answers."""
        check_fn = self.names.fn("{c}_verify_{item}", c=mid, item=m.item)
        status_fn = self.names.fn("{c}_status", c=mid)
        m.functions.append(
            {
                "name": check_fn,
                "description": f"Verify that the {m.item} at {st['holder']} may be processed by the {noun}.",
                "effect": {"type": "machine_check", "component": mid},
            }
        )
        m.functions.append(
            {
                "name": status_fn,
                "description": f"Report whether the {noun} is ready.",
                "effect": {"type": "machine_status", "component": mid},
            }
        )
        verified = m.event(
            f"{pid}_verified",
            {"kind": "outcome", "function": check_fn, "outcome": "verified"},
            f"The {m.item} is verified for the {noun}.",
        )
        refused = m.event(
            f"{pid}_not_verified",
            {"kind": "outcome", "function": check_fn, "outcome": "not_verified"},
            f"The {m.item} may not be processed by the {noun}.",
        )
        ready = m.event(
            f"{pid}_ready", {"kind": "outcome", "function": status_fn, "outcome": "ready"}, f"The {noun} is ready."
        )
        busy = m.event(
            f"{pid}_not_ready",
            {"kind": "outcome", "function": status_fn, "outcome": "not_ready"},
            f"The {noun} is not ready.",
        )
        m.react(refused, f"{m.item} not verified")
        m.react(busy, f"{noun} not ready")
        m.step(
            st["at"],
            f"{check_fn}()",
            f"When {sensor} sees the {m.item} at the {st['place']} stop, verify that it may be processed.",
        )
        m.step(verified, f"{status_fn}()", f"When the {m.item} is verified, check the status of the {noun}.")
        return ready

    def check_machine(self, m: _Module, holder: str, at: float, cd: CheckDraw) -> dict[str, str]:
        cid = self.names.machine(cd.noun)
        m.components.append(
            {
                "kind": "process_machine",
                "id": cid,
                "process": cd.process,
                "holder": holder,
                "position": [round(at, 3), self.rng.choice((0.15, -0.15))],
                "description": f"The {cd.noun} checks the {m.item} at {holder} ({cd.what}).",
            }
        )
        fn = self.names.fn(self.names.check_fn_style, item=m.item, c=cid)
        m.functions.append(
            {
                "name": fn,
                "description": f"Let the {cd.noun} check the {m.item} at {holder}.",
                "effect": {"type": "machine_check", "component": cid},
            }
        )
        ok = m.event(
            "check_ok", {"kind": "outcome", "function": fn, "outcome": "verified"}, f"The {m.item} passes {cd.what}."
        )
        bad = m.event(
            "check_bad",
            {"kind": "outcome", "function": fn, "outcome": "not_verified"},
            f"The {m.item} fails {cd.what}.",
        )
        return {"fn": fn, "ok": ok, "bad": bad, "what": cd.what, "noun": cd.noun, "process": cd.process}

    def driven_belt(
        self, m: _Module, role: str, start: tuple[float, float], end: tuple[float, float], speed: float, what: str
    ) -> dict:
        bid = self.names.belt(role)
        m.components.append(
            {
                "kind": "conveyor",
                "id": bid,
                "start": [round(start[0], 3), round(start[1], 3)],
                "end": [round(end[0], 3), round(end[1], 3)],
                "speed": speed,
                "description": f"The {_human(role)} belt {bid} {what}; it moves only when it is run.",
            }
        )
        fn = self.names.fn(self.names.run_style, b=bid)
        length = math.hypot(end[0] - start[0], end[1] - start[1])
        need = math.ceil((length + 0.1) / speed)
        t = self.rng.choice(range(need + 1, need + 5))
        m.functions.append(
            {
                "name": fn,
                "description": f"Run the {_human(role)} belt for some seconds.",
                "params": [
                    {"name": "direction", "type": "string", "enum": ["forward", "reverse"]},
                    {"name": "time", "type": "float", "min": 0.5, "max": 30, "typical": [self.rng.choice((2, 3, 4))]},
                ],
                "examples": [f"{fn}('forward', {self.rng.choice((2, 3, 4))})"],
                "effect": {"type": "conveyor_run", "component": bid},
            }
        )
        rid = _ident(role).lower()
        m.event(
            f"{rid}_running",
            {"kind": "outcome", "component": bid, "outcome": "started"},
            f"{bid} runs for {{{{ data.time }}}} seconds.",
            source="Operator",
        )
        stopped = m.event(
            f"{rid}_stopped", {"kind": "outcome", "component": bid, "outcome": "stopped"}, f"{bid} has stopped."
        )
        failed = m.event(
            f"{rid}_failed", {"kind": "outcome", "component": bid, "outcome": "failed"}, f"{bid} does not move."
        )
        m.react(failed, f"{_human(role)} belt stuck")
        m.faults.append(
            {"fault": "conveyor_stuck", "module": m.mid, "component": bid, "on_call": {"function": fn, "n": 1}}
        )
        return {"id": bid, "fn": fn, "time": t, "stopped": stopped}

    def tag_reader(self, m: _Module, belt: str, st: dict) -> dict[str, str]:
        """An RFID reader at the stop ``st``, its read function, its read / failed events (a
        failed read is alerted) and its fault; returns the function and the read event."""
        item = m.item
        rid = self.names.unique(f"{self.rng.choice(('RF', 'TR', 'ID', 'RD'))}{self.names.number()}")
        m.components.append(
            {
                "kind": "rfid_reader",
                "id": rid,
                "conveyor": belt,
                "at": m.components[[c.get("id") for c in m.components].index(st["holder"])]["at"],
                "description": f"The tag reader {rid} reads the tag of the {item} at {st['holder']}.",
            }
        )
        fn = self.names.fn(
            self.rng.choice(("read_{r}", "scan_{item}_tag", "{r}_read", "read_{item}_tag")), r=rid, item=item
        )
        m.functions.append(
            {
                "name": fn,
                "description": f"Read the tag of the {item} at {st['holder']}.",
                "effect": {"type": "rfid_read", "component": rid},
            }
        )
        read = m.event(
            "tag_read",
            {"kind": "outcome", "component": rid, "outcome": "read"},
            f"Tag of the {item}: {{{{ data.info }}}}",
        )
        failed = m.event(
            "tag_failed", {"kind": "outcome", "component": rid, "outcome": "failed"}, "The tag cannot be read."
        )
        m.react(failed, "tag unreadable")
        m.faults.append({"fault": "rfid_fail", "module": m.mid, "component": rid, "t": 0})
        return {"fn": fn, "read": read, "reader": rid}

    def switch_lane(self, m: _Module, belt: str, st: dict) -> dict[str, Any]:
        """A switch just after the stop ``st`` that pushes the object down a short chute onto a
        driven reject belt (with a sensor whose step runs it), its set function and events (a
        stuck switch is alerted) and faults. Returns the function, the two values, the set
        event and the lane."""
        item, items = m.item, self.domain.items
        divert_v, pass_v = self.rng.choice(_SWITCH_VALUES)
        sw = self.names.unique(self.rng.choice(_SWITCH_NOUNS))
        sw_at = m.components[[c.get("id") for c in m.components].index(st["holder"])]["at"] + 0.2
        lane_len = self.rng.choice((0.35, 0.45, 0.55))
        side = self.rng.choice((-1, 1))
        # A short chute (always running) from the switch to the driven reject belt: the belt's
        # sensor sees only what the switch pushed off (a passing object stays far from it).
        chute = self.names.belt("chute")
        m.components.append(
            {
                "kind": "conveyor",
                "id": chute,
                "start": [round(sw_at, 3), 0.03 * side],
                "end": [round(sw_at, 3), 0.2 * side],
                "speed": 0.1,
                "description": f"The chute {chute} runs all the time and takes what the switch pushes off to the reject belt.",
            }
        )
        lane = self.driven_belt(
            m,
            "reject",
            (sw_at, 0.23 * side),
            (sw_at, (0.23 + lane_len) * side),
            self.rng.choice((0.1, 0.15, 0.2)),
            f"takes the rejected {items} to the bin",
        )
        m.components[[c.get("id") for c in m.components].index(chute)]["feeds"] = lane["id"]
        m.components.append(
            {
                "kind": "switch",
                "id": sw,
                "conveyor": belt,
                "at": round(sw_at, 3),
                "divert_to": chute,
                "diverting": [divert_v],
                "passing": [pass_v],
                "description": f"The {_human(sw)} pushes the next {item} into the reject lane when set to {divert_v}, or lets it go on when set to {pass_v}.",
            }
        )
        sfn = self.names.fn(self.names.switch_fn_style, s=sw, item=item)
        m.functions.append(
            {
                "name": sfn,
                "description": f"Set the {_human(sw)} for the next {item}.",
                "params": [
                    {
                        "name": "action",
                        "type": "string",
                        "enum": [divert_v, pass_v],
                        "description": f"'{divert_v}' sends the {item} to the reject lane, '{pass_v}' lets it go on.",
                    }
                ],
                "examples": [f"{sfn}('{pass_v}')", f"{sfn}('{divert_v}')"],
                "effect": {"type": "switch_set", "component": sw},
            }
        )
        sw_set = m.event(
            "switch_set",
            {"kind": "outcome", "component": sw, "outcome": "set"},
            f"The {_human(sw)} is set to {{{{ data.action }}}}.",
        )
        sw_stuck = m.event(
            "switch_stuck",
            {"kind": "outcome", "component": sw, "outcome": "failed"},
            f"The {_human(sw)} does not move.",
        )
        m.react(sw_stuck, f"{_human(sw)} stuck")
        m.faults.append(
            {"fault": "switch_stuck", "module": m.mid, "component": sw, "on_call": {"function": sfn, "n": 1}}
        )
        return {"fn": sfn, "divert": divert_v, "pass": pass_v, "set": sw_set, "lane": lane, "human": _human(sw)}

    # --- a process line ----------------------------------------------------------------------
    def process_line(
        self, m: _Module, stations: int, last_check: bool, feeds: str | None, reject: bool, tag_stop: bool = False
    ) -> dict:
        """Main belt (always on) with an entry stop, ``stations`` machine stations and, with
        ``last_check``, a check stop (whose result sets a switch when ``reject``); with
        ``tag_stop``, a last stop with no machine (``check_stop``, for a tag reader)."""
        sp, speed = self.spacing, self.speed
        entry_at = 0.15
        stops = [entry_at + sp * (i + 1) for i in range(stations + (1 if last_check or tag_stop else 0))]
        end = (stops[-1] if stops else entry_at) + (0.45 if reject else 0.3)
        main = self.names.belt("main")
        comp: dict[str, Any] = {
            "kind": "conveyor",
            "id": main,
            "start": [0.0, 0.0],
            "end": [round(end, 3), 0.0],
            "speed": speed,
            "description": f"The main belt {main} runs all the time and carries the {self.domain.items} past the stops.",
        }
        if feeds:
            comp["feeds"] = feeds
        m.components.append(comp)
        entry_place = self.rng.choice(_ENTRY_PLACES)
        entry = self.stop_at(m, main, entry_at, entry_place)
        m.step(
            entry["at"],
            f"{entry['fn']}()",
            f"When {entry['sensor']} sees a {m.item} at the {entry['place']} stop, open {entry['holder']} to let it in.",
        )
        for i in range(stations):
            self.machine_station(m, main, stops[i])
        out: dict[str, Any] = {"main": main, "end": end, "entry": entry}
        if last_check:
            cd = self.rng.choice(self.domain.checks)
            st = self.stop_at(m, main, stops[-1], cd.place)
            chk = self.check_machine(m, st["holder"], stops[-1], cd)
            m.step(
                st["at"],
                f"{chk['fn']}()",
                f"When {st['sensor']} sees the {m.item} at the {st['place']} stop, let the {chk['noun']} check it.",
            )
            out.update(check=chk, check_stop=st)
        elif tag_stop:
            out["check_stop"] = self.stop_at(m, main, stops[-1], self.rng.choice(_TAG_PLACES))
        return out

    # --- families ---------------------------------------------------------------------------------
    def line(self) -> None:
        item, items = self.domain.item, self.domain.items
        m = self.module(
            item.capitalize(),
            f"responsible for taking one {item} at a time through its stations",
            f"process one {item} of '<product>'",
        )
        self.common(m)
        stations = self.rng.choice((1, 2, 3))
        check = self.rng.random() < 0.6
        p = self.process_line(m, stations, check, None, reject=False)
        if check:
            chk, st = p["check"], p["check_stop"]
            m.step(chk["ok"], f"{st['fn']}()", f"When the {item} passes {chk['what']}, open {st['holder']}.")
            m.react(chk["bad"], f"{item} failed {chk['what']}")
            m.extra["check"] = chk
        lo = self.rng.choice((0.3, 0.4, 0.5, 0.6))
        x0 = p["end"] + 0.05
        out = self.driven_belt(
            m,
            "outfeed",
            (x0, 0.0),
            (x0 + lo, 0.0),
            self.rng.choice((0.1, 0.15, 0.2)),
            f"takes the finished {items} away",
        )
        m.components[0]["feeds"] = out["id"]
        sid, _ = self.sensor(m, out["id"], 0.03, "outfeed", "on_outfeed", range_m=0.03)
        m.step(
            "on_outfeed",
            f"{out['fn']}('forward', {out['time']})",
            f"When {sid} sees the {item} on the outfeed, run {out['id']} forward for {out['time']} seconds.",
        )
        m.done = [out["stopped"]]
        m.extra["stations"] = stations

    def divert(self) -> None:
        item = self.domain.item
        m = self.module(
            item.capitalize(),
            f"responsible for checking each {item} and sending those that fail to the reject lane",
            "",
        )
        self.common(m)
        stations = self.rng.choice((0, 1))
        p = self.process_line(m, stations, True, None, reject=True)
        chk, st = p["check"], p["check_stop"]
        m.capability = f"check one {item} of '<product>' and send it on if it passes {chk['what']}"
        rfid = self.rng.random() < 0.5
        if rfid:  # read the tag first, then check
            tag = self.tag_reader(m, p["main"], st)
            # The check step becomes: at the stop, read the tag; when read, check.
            check_step = m.steps.pop()
            m.step(
                st["at"],
                f"{tag['fn']}()",
                f"When {st['sensor']} sees the {item} at the {st['place']} stop, read its tag.",
            )
            m.step(tag["read"], check_step["do"], f"When the tag is read, let the {chk['noun']} check the {item}.")
        sw = self.switch_lane(m, p["main"], st)
        sfn, divert_v, pass_v = sw["fn"], sw["divert"], sw["pass"]
        m.step(
            chk["ok"], f"{sfn}('{pass_v}')", f"When the {item} passes {chk['what']}, set the {sw['human']} to {pass_v}."
        )
        m.step(
            chk["bad"],
            f"{sfn}('{divert_v}')",
            f"When the {item} fails {chk['what']}, set the {sw['human']} to {divert_v}.",
        )
        m.step(sw["set"], f"{st['fn']}()", f"When the {sw['human']} is set, open {st['holder']}.")
        lane = sw["lane"]
        lane_sid, _ = self.sensor(m, lane["id"], 0.03, "reject lane", "in_reject_lane", range_m=0.03)
        m.step(
            "in_reject_lane",
            f"{lane['fn']}('forward', {lane['time']})",
            f"When {lane_sid} sees the {item} in the reject lane, run {lane['id']} forward for {lane['time']} seconds.",
        )
        exit_sid, _ = self.sensor(m, p["main"], p["end"] - 0.06, "exit", "at_exit")
        m.done = ["at_exit", lane["stopped"]]
        m.extra.update(check=chk, switch=(divert_v, pass_v), rfid=rfid, stations=stations)

    def sort(self) -> None:
        """The switch is set from the job, not from a machine: the tag read at the last stop is
        compared with the condition the order names (``task_patterns`` read it out of the task)."""
        item = self.domain.item
        m = self.module(
            item.capitalize(),
            f"responsible for reading the tag of each {item} and sending those the job names to the reject lane",
            "",
        )
        self.common(m)
        stations = self.rng.choice((0, 1))
        p = self.process_line(m, stations, False, None, reject=True, tag_stop=True)
        st = p["check_stop"]
        phrase = self.rng.choice(_CRITERION_PHRASES)
        m.capability = f"check one {item} of '<product>', {phrase} '<criterion>'"
        verb = phrase.rsplit(" ", 1)[-1]
        m.extra["task_patterns"] = [f"{verb} '(?P<criterion>[^']+)'"]
        m.extra["criteria"] = self.rng.sample(_CONDITIONS, k=4)
        tag = self.tag_reader(m, p["main"], st)
        m.step(
            st["at"], f"{tag['fn']}()", f"When {st['sensor']} sees the {item} at the {st['place']} stop, read its tag."
        )
        sw = self.switch_lane(m, p["main"], st)
        sfn, divert_v, pass_v = sw["fn"], sw["divert"], sw["pass"]
        match = "task.criterion and task.criterion in data.info"
        text, reason = self.rng.choice(_CRITERION_TEXTS)
        m.step(
            tag["read"],
            f"{sfn}('{{{{ '{divert_v}' if {match} else '{pass_v}' }}}}')",
            text.format(sw=sw["human"], d=divert_v, p=pass_v),
            reason.format(sw=sw["human"], d=divert_v, p=pass_v, m=match),
        )
        m.step(sw["set"], f"{st['fn']}()", f"When the {sw['human']} is set, open {st['holder']}.")
        lane = sw["lane"]
        lane_sid, _ = self.sensor(m, lane["id"], 0.03, "reject lane", "in_reject_lane", range_m=0.03)
        m.step(
            "in_reject_lane",
            f"{lane['fn']}('forward', {lane['time']})",
            f"When {lane_sid} sees the {item} in the reject lane, run {lane['id']} forward for {lane['time']} seconds.",
        )
        self.sensor(m, p["main"], p["end"] - 0.06, "exit", "at_exit")
        m.done = ["at_exit", lane["stopped"]]
        m.extra.update(switch=(divert_v, pass_v), rfid=True, stations=stations)

    def cell(self) -> None:
        item, items = self.domain.item, self.domain.items
        label_a = self.rng.choice(("Process", "Prep", "Finishing", "Treatment", "Work"))
        a = self.module(
            label_a,
            f"responsible for taking one {item} at a time through its stations to the pick cell",
            f"process one {item} of '<product>'",
        )
        storage_word = self.rng.choice(self.domain.storage)
        label_b = self.rng.choice(("Stacking", "Loading", "Pick", "Packing", "Stowing"))
        b = self.module(
            label_b,
            f"responsible for setting every {item} that reaches its pick stop onto a free place of the {storage_word}",
            f"stack the {item} onto the {storage_word}",
        )
        self.common(a)
        self.common(b)
        stations = self.rng.choice((1, 2))
        pick_belt = self.names.belt("pick")
        p = self.process_line(a, stations, False, f"{b.mid}.{pick_belt}", reject=False)
        exit_sid, _ = self.sensor(a, p["main"], p["end"] - 0.05, "exit", "at_exit")
        a.done = ["at_exit"]
        a.extra["stations"] = stations
        a.extra["origin"] = [0.0, 0.0]
        b.extra["origin"] = [round(p["end"] + 0.05, 3), 0.0]
        b.extra["task_start"] = "with_previous"
        # the pick cell
        b.components.append(
            {
                "kind": "conveyor",
                "id": pick_belt,
                "start": [0.0, 0.0],
                "end": [0.5, 0.0],
                "speed": self.speed,
                "description": f"The pick belt {pick_belt} brings the {items} from the {a.name} to the pick stop.",
            }
        )
        pick_place = self.rng.choice(("pick", "take-off", "grip"))
        st = self.stop_at(b, pick_belt, 0.35, pick_place)
        rows = self.rng.sample(_ROW_LETTERS, k=self.rng.choice((1, 2)))
        cols0 = self.rng.choice((1, 10, 20))
        cols = list(range(cols0, cols0 + self.rng.choice((3, 4, 5))))
        sto = self.names.unique(f"{storage_word}_{self.names.number()}" if self.rng.random() < 0.5 else storage_word)
        slots = [f"{r}_{c}" for r in rows for c in cols]
        b.components.append(
            {
                "kind": "shelf_storage",
                "id": sto,
                "origin": [0.15, 0.33],
                "rows": rows,
                "columns": cols,
                "pitch": 0.08,
                "description": f"The {storage_word} {sto} has {len(slots)} places, {slots[0]} to {slots[-1]}.",
            }
        )
        arm = self.names.unique(
            self.rng.choice(("arm", "picker", "stacker", "robot_arm", "gripper")) + f"_{self.names.number()}"
        )
        pos_name = self.rng.choice(_PICK_POSITIONS)
        b.components.append(
            {
                "kind": "robot_arm",
                "id": arm,
                "base": [0.35, 0.16],
                "storage": sto,
                "positions": {pos_name: {"holder": st["holder"]}},
                "pick_time": self.rng.choice((1.5, 2.0, 2.5)),
                "place_time": self.rng.choice((1.0, 1.5)),
                "reset_time": self.rng.choice((1.5, 2.0)),
                "description": f"The arm {arm} picks the {item} at the {_human(pos_name)} and sets it onto a place of {sto}.",
            }
        )
        positions = [pos_name, *slots]
        free_fn = self.names.fn(
            self.rng.choice(("find_free_{w}", "free_place_{w}", "query_{w}", "next_free_{w}")), w=storage_word
        )
        pick_fn = self.names.fn(
            self.rng.choice(("pick_{item}", "{arm}_pick", "grab_{item}", "lift_{item}")), item=item, arm=arm
        )
        place_fn = self.names.fn(
            self.rng.choice(("place_{item}", "{arm}_place", "put_{item}", "set_down_{item}")), item=item, arm=arm
        )
        home_fn = self.names.fn(self.rng.choice(("home_{arm}", "{arm}_home", "park_{arm}", "retract_{arm}")), arm=arm)
        pos_param = {
            "name": "position",
            "type": "string",
            "enum": positions,
            "description": f"'{pos_name}' or a place such as '{slots[0]}'.",
        }
        b.functions += [
            {
                "name": free_fn,
                "description": f"Find a free place on {sto}.",
                "effect": {"type": "query_free_shelf", "component": sto},
            },
            {
                "name": pick_fn,
                "description": f"Let the arm pick the {item} at a position.",
                "params": [pos_param],
                "examples": [f"{pick_fn}('{pos_name}')"],
                "effect": {"type": "arm_pick", "component": arm},
            },
            {
                "name": place_fn,
                "description": f"Let the arm set the {item} it holds onto a position.",
                "params": [pos_param],
                "examples": [f"{place_fn}('{slots[-1]}')"],
                "effect": {"type": "arm_place", "component": arm},
            },
            {
                "name": home_fn,
                "description": "Move the arm back to its home pose.",
                "effect": {"type": "arm_reset", "component": arm},
            },
        ]
        free = b.event(
            "place_free",
            {"kind": "outcome", "function": free_fn, "outcome": "found"},
            f"Place {{{{ data.position }}}} of {sto} is free.",
        )
        full = b.event("storage_full", {"kind": "outcome", "function": free_fn, "outcome": "none"}, f"{sto} is full.")
        b.react(full, f"{storage_word} full")
        picked = b.event(
            "picked",
            {"kind": "outcome", "function": pick_fn, "outcome": "finished"},
            f"The arm holds the {item} from {{{{ data.position }}}}.",
        )
        pick_failed = b.event(
            "pick_failed",
            {"kind": "outcome", "function": pick_fn, "outcome": "failed"},
            "The arm could not pick at {{ data.position }}.",
        )
        b.react(pick_failed, "arm pick error")
        placed = b.event(
            "placed",
            {"kind": "outcome", "function": place_fn, "outcome": "finished"},
            f"The {item} is on place {{{{ data.position }}}}.",
        )
        place_failed = b.event(
            "place_failed",
            {"kind": "outcome", "function": place_fn, "outcome": "failed"},
            "The arm could not place at {{ data.position }}.",
        )
        b.react(place_failed, "arm place error")
        home = b.event("arm_home", {"kind": "outcome", "function": home_fn, "outcome": "finished"}, "The arm is home.")
        b.interlocks.append(
            {
                "id": "arm_moving",
                "text": "the arm is moving",
                "blocks": [pick_fn, place_fn, home_fn],
                "on_calls": [pick_fn, place_fn, home_fn],
                "until": [picked, pick_failed, placed, place_failed, home],
                "timeout_s": 30,
            }
        )
        b.faults.append({"fault": "arm_pick_fail", "module": b.mid, "component": arm, "t": 0})
        b.step(
            st["at"],
            f"{free_fn}()",
            f"When {st['sensor']} sees a {item} at the {st['place']} stop, find a free place on {sto}.",
        )
        b.step(
            free,
            f"{pick_fn}('{pos_name}')",
            f"When a free place is known, let the arm pick the {item} at the {pos_name}.",
        )
        b.step(
            picked,
            f"{place_fn}('{{{{ memory.place_free.position }}}}')",
            f"When the arm holds the {item}, set it onto the free place.",
        )
        b.step(placed, f"{home_fn}()", f"When the {item} is on its place, move the arm home.")
        b.done = [home]
        b.extra.update(storage=sto, slots=slots, storage_word=storage_word)

    # --- the plant ---------------------------------------------------------------------------------
    def plant(self, prompts: str) -> dict:
        getattr(self, self.family)()
        item, items = self.domain.item, self.domain.items
        name = f"gen_{self.family}_{self.seed}"
        modules = {}
        for m in self.modules:
            mod: dict[str, Any] = {
                "name": m.name,
                "role": m.role,
                "capabilities": [m.capability],
            }
            if "origin" in m.extra:
                mod["origin"] = m.extra["origin"]
            if "task_start" in m.extra:
                mod["task_start"] = m.extra["task_start"]
            if "task_patterns" in m.extra:
                mod["task_patterns"] = m.extra["task_patterns"]
            mod["component_intro"] = f"The {m.name} has these parts:"
            mod["components"] = m.components
            mod["functions"] = m.functions
            mod["events"] = m.events
            if m.interlocks:
                mod["interlocks"] = m.interlocks
            mod["expected_reactions"] = m.reactions
            mod["sop"] = [
                {
                    "name": _ident(m.name).lower(),
                    "title": f"One {item} through the {m.name}",
                    "done": m.done,
                    "steps": m.steps,
                }
            ]
            modules[m.mid] = mod
        agents: dict[str, Any] = {
            f"{m.mid}_operator": {"role": "operator", "module": m.mid, "model": "default"} for m in self.modules
        }
        agents["manager"] = {"role": "manager", "subscription": {"include": [{"levels": ["planning"]}]}}
        agents["reporter"] = {"role": "summarizer", "subscription": {"include": [{}]}}
        order, tasks = self.order(self.products[0], 2)
        return {
            "plant": {
                "name": name,
                "description": f"A generated plant of family '{self.family}' (seed {self.seed}) that handles {items}.",
                "clock_start": self.rng.choice(_CLOCKS),
                "prompts": prompts,
                "manager_scope": self.scope,
            },
            "models": {"default": "local/gemma3-270m"},
            "objects": {item: {"id_prefix": item, "shape": self.domain.shape}},
            "modules": modules,
            "planning_examples": [{"order": order, "tasks": tasks}],
            "agents": agents,
        }

    @property
    def criterion(self) -> str | None:
        """The condition a ``sort`` plant's default order rejects (None for other families)."""
        crit = self.modules[0].extra.get("criteria")
        return crit[0] if crit else None

    def tasks(self, product: str, criterion: str | None = None) -> list[dict]:
        out = []
        for m in self.modules:
            task = m.capability.replace("<product>", product)
            task = task.replace("<criterion>", criterion or self.criterion or "")
            out.append({"module": m.mid, "task": task})
        return out

    def order(self, product: str, n: int, criterion: str | None = None) -> tuple[str, list[dict]]:
        item, items = self.domain.item, self.domain.items
        verb = {"line": "process", "divert": "check", "sort": "check", "cell": "process and stack"}[self.family]
        order = f"{verb} {NUMBER_WORDS[n]} {items if n > 1 else item} of {product}"
        if self.family == "sort":
            order += f", rejecting any whose tag says '{criterion or self.criterion}'"
        return order, [t for _ in range(n) for t in self.tasks(product, criterion)]

    def first_conveyor(self) -> tuple[str, str]:
        m = self.modules[0]
        return m.mid, next(c["id"] for c in m.components if c["kind"] == "conveyor")

    def scenario(self, name: str, gap_min: int) -> dict:
        order, _ = self.order(self.products[0], 2)
        mid, belt = self.first_conveyor()
        gap = gap_min + self.rng.choice((0, 2, 4))
        arrivals = []
        bad = "check" in self.modules[0].extra and self.family == "divert"
        for i in range(2):
            obj: dict[str, Any] = {
                "id": f"{self.domain.item}{i + 1}",
                "kind": self.domain.item,
                "description": f"{self.products[0]} {self.domain.item}",
            }
            if bad and i == 1:
                obj["data"] = {"reject": [self.modules[0].extra["check"]["process"]]}
            if self.family == "sort":
                cond = self.criterion if i == 1 else "ok"
                obj["rfid"] = f"{self.domain.item} {1000 + i + 1}: {self.products[0]}, condition: {cond}"
            elif self.modules[0].extra.get("rfid"):
                obj["rfid"] = f"{self.domain.item} {1000 + i + 1}: {self.products[0]}"
            arrivals.append({"t": i * gap, "module": mid, "conveyor": belt, "at": 0.05, "object": obj})
        return {
            "plant": name,
            "description": f"Two {self.domain.items} arrive {gap} s apart"
            + ("; the second one fails the check" if bad else "")
            + ("; the second one's tag names the rejected condition" if self.family == "sort" else "")
            + ".",
            "seed": 0,
            "order": order,
            "arrivals": arrivals,
        }

    def spec(self, name: str, gap_min: int) -> dict:
        """A generator spec: recipes of 1-3 objects (and for the divert family some that fail the
        check, for a line with a check a failing one: an unexpected event) plus the faults of the
        plant's parts."""
        item = self.domain.item
        mid, belt = self.first_conveyor()
        first = self.modules[0]
        variables: dict[str, list[Any]] = {
            "product": list(self.products),
            "gap": [gap_min, gap_min + 2, gap_min + 5, gap_min + 10],
            "arrival": [0, 2, 5],
            # a power cut while the first object is on its way (seconds after its arrival)
            "power_cut": sorted({max(2, gap_min // 4), max(3, gap_min // 2), max(4, 3 * gap_min // 4)}),
        }
        recipes = []
        check = first.extra.get("check")
        rfid = first.extra.get("rfid")
        sort = self.family == "sort"
        plans = {n: self.order("PRODUCT", n, "CRITERION" if sort else None) for n in (1, 2, 3)}
        if sort:  # the condition the order rejects, and the one the other tags name
            crit = first.extra["criteria"]
            variables["verdict"] = [{"criterion": c, "other": o} for c in crit for o in ("ok", *crit) if o != c]

        def fill(text: str) -> str:
            return text.replace("PRODUCT", "{{ product }}").replace("CRITERION", "{{ verdict.criterion }}")

        def plan_of(n: int) -> list[dict]:
            return [{k: fill(v) for k, v in t.items()} for t in plans[n][1]]

        def arrivals(n: int, bad: int | None) -> str:
            lines = []
            for i in range(n):
                data = ""
                if bad is not None and i == bad and check:
                    data = f", data: {{reject: [{check['process']}]}}"
                if sort:
                    cond = "verdict.criterion" if i == bad else "verdict.other"
                    tag = f', rfid: "{item} {{{{ 1000 + {i} }}}}: {{{{ product }}}}, condition: {{{{ {cond} }}}}"'
                else:
                    tag = f', rfid: "{item} {{{{ 1000 + {i} }}}}: {{{{ product }}}}"' if rfid else ""
                lines.append(
                    f"  - {{t: {{{{ arrival + {i} * gap }}}}, module: {mid}, conveyor: {belt}, at: 0.05, "
                    f"object: {{id: {item}{i + 1}, kind: {item}, description: '{{{{ product }}}} {item}'{tag}{data}}}}}"
                )
            return f"plant: {name}\narrivals:\n" + "\n".join(lines) + "\n"

        for n, weight in ((1, 1.0), (2, 2.0), (3, 1.0)):
            order = fill(plans[n][0])
            recipes.append(
                {
                    "name": f"{NUMBER_WORDS[n]}_{self.domain.items if n > 1 else item}",
                    "weight": weight,
                    "order": order,
                    "plan": plan_of(n),
                    "scenario": arrivals(n, None),
                }
            )
        if check or sort:
            for n, bad in ((1, 0), (2, 1)) if check else ((1, 0), (2, 1), (2, 0), (3, 1)):
                order = fill(plans[n][0])
                r = {
                    "name": f"{NUMBER_WORDS[n]}_{self.domain.items if n > 1 else item}_one_bad"
                    + (f"_{NUMBER_WORDS[bad + 1]}" if sort and n > 1 else ""),
                    "weight": 1.5 if self.family in ("divert", "sort") else 0.5,
                    "order": order,
                    "plan": plan_of(n),
                    "scenario": arrivals(n, bad),
                }
                if self.family == "line":
                    r["situation"] = "check_failed"
                recipes.append(r)
        if self.family == "cell":  # some places of the storage already taken
            b = self.modules[1]
            slots = b.extra["slots"]
            taken = slots[: self.rng.choice((1, 2))]
            inv = "".join(
                f"  - {{module: {b.mid}, storage: {b.extra['storage']}, position: {s}, workpiece: {{id: stored_{item}{k + 1}, kind: {item}, description: old {item}}}}}\n"
                for k, s in enumerate(taken)
            )
            scen = arrivals(2, None).replace("arrivals:\n", f"inventory:\n{inv}arrivals:\n")
            recipes.append(
                {
                    "name": f"two_{self.domain.items}_{b.extra['storage_word']}_part_full",
                    "weight": 1.5,
                    "order": plans[2][0].replace("PRODUCT", "{{ product }}"),
                    "plan": plan_of(2),
                    "scenario": scen,
                }
            )
        faults = [f for m in self.modules for f in m.faults]
        # one template per fault kind: a component drawn from a fault variable
        by_kind: dict[str, list[dict]] = {}
        for f in faults:
            by_kind.setdefault(f["fault"], []).append(f)
        templates, fault_variables = [], {}
        for kind, fs in by_kind.items():
            if len(fs) == 1:
                templates.append(fs[0])
                continue
            var = f"{kind}_target"
            fault_variables[var] = [{k: v for k, v in f.items() if k != "fault"} for f in fs]
            t: dict[str, Any] = {"fault": kind, "module": f"{{{{ {var}.module }}}}"}
            if "component" in fs[0]:
                t["component"] = f"{{{{ {var}.component }}}}"
            if "on_call" in fs[0]:
                t["on_call"] = {"function": f"{{{{ {var}.on_call.function }}}}", "n": 1}
            elif "t" in fs[0]:
                t["t"] = fs[0]["t"] if not isinstance(fs[0]["t"], str) else fs[0]["t"]
            templates.append(t)
        return {
            "plant": name,
            "variables": variables,
            "recipes": recipes,
            "fault_rate": 0.5,
            "unexpected_ratio": 0.3,
            "faults": templates,
            "fault_variables": fault_variables,
        }


# --- the API -------------------------------------------------------------------------------------


@dataclass
class GeneratedPlant:
    family: str
    seed: int  # the seed asked for
    plant_yaml: str
    generator_yaml: str
    scenario_yaml: str
    name: str
    #: The derived seeds drawn, the last one the plant's (earlier ones failed the check, with why).
    attempts: list[tuple[int, str]] = field(default_factory=list)
    #: What was drawn: domain, stations, speeds... (for reports).
    facts: dict[str, Any] = field(default_factory=dict)

    @property
    def draw_seed(self) -> int:
        return self.attempts[-1][0] if self.attempts else self.seed


def _dump(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, width=120, allow_unicode=True)


def _same(backend: Any, _model: str) -> Any:
    """The one backend for every model of an episode."""
    return backend


class _DrawError(ValueError):
    """A draw that is not a valid plant."""


def _draw(family: str, seed: int, prompts: str, prechecks: float = 0.0) -> tuple[str, str, str, str, dict]:
    """One draw: the plant, its spec and its default scenario. Objects arrive one after the other,
    each after the one before is done (the SOP's first step answers an object reaching the entry
    stop), so the gap between arrivals is measured: one object's cycle on the twin, plus margin."""
    b = _Builder(family, seed, prechecks)
    plant = b.plant(prompts)
    name = plant["plant"]["name"]
    header = (
        f"# Generated by shopfloor.dataset.procgen: family {family!r}, draw seed {seed}.\n"
        f"# Domain: {b.domain.items}; do not edit by hand (regenerate instead).\n"
    )
    cycle, per_cycle = _cycle_time(b, header + _dump(plant), name)
    if not math.isfinite(cycle):
        raise _DrawError("one object does not complete its cycle with the SOP teacher")
    # An operator's window must hold the events of an object's cycle and of the next one's
    # start (the SOP program finds its place in the procedure from the calls it shows).
    history = max(40, 2 * per_cycle + 8)
    for agent in plant["agents"].values():
        if agent["role"] == "operator" and history > 40:
            agent["history"] = history
    plant_yaml = header + _dump(plant)
    gap_min = math.ceil(cycle) + 3
    facts = {
        "domain": b.domain.items,
        "modules": [m.mid for m in b.modules],
        "stations": [m.extra.get("stations") for m in b.modules],
        "speed": b.speed,
        "spacing": b.spacing,
        "alert": b.alert,
        "idle": b.idle,
        "sop_steps": sum(len(m.steps) for m in b.modules),
        "cycle_s": cycle,
        "events_per_cycle": per_cycle,
    }
    return plant_yaml, _dump(b.spec(name, gap_min)), _dump(b.scenario(name, gap_min)), name, facts


def _cycle_time(b: _Builder, plant_yaml: str, name: str) -> tuple[float, int]:
    """Plant seconds the SOP teacher takes for one object (the longest of its paths: for a
    check that sends objects to a reject lane, a failing one too; inf if one does not
    complete) and the most events one module logs for it."""
    from services.twin_mujoco import parse_scenario
    from shopfloor.orchestration.episode import Episode
    from shopfloor.plant.loader import PlantError, parse_plant
    from shopfloor.teacher import SopTeacher

    try:
        loaded = parse_plant(plant_yaml, f"<{name}>", check_files=False)
    except PlantError as exc:
        raise _DrawError(f"invalid: {str(exc).splitlines()[0]}") from None
    mid, belt = b.first_conveyor()
    order, tasks = b.order(b.products[0], 1)
    check = b.modules[0].extra.get("check")
    variants: list[dict] = [{}]
    if b.family == "divert" and check:
        variants.append({"data": {"reject": [check["process"]]}})
    if b.family == "sort":
        tag = f"{b.domain.item} 1000: {b.products[0]}, condition:"
        variants = [{"rfid": f"{tag} ok"}, {"rfid": f"{tag} {b.criterion}"}]
    worst, events = 0.0, 0
    for extra in variants:
        obj = {"id": "probe", "kind": b.domain.item, "description": f"{b.products[0]} {b.domain.item}", **extra}
        text = _dump(
            {
                "plant": name,
                "order": order,
                "arrivals": [{"t": 0, "module": mid, "conveyor": belt, "at": 0.05, "object": obj}],
            }
        )
        sc = parse_scenario(text, f"<{name} probe>", plant=loaded.plant)
        teacher = SopTeacher(loaded, plans={order: tasks})
        with Episode(loaded, functools.partial(_same, teacher), scenario=sc, seed=0, record=False) as ep:
            result = ep.run(max_sim_s=300)
        if result.state != "completed":
            return math.inf, 0
        worst = max(worst, result.sim_seconds)
        for m in loaded.plant.modules.values():
            events = max(events, sum(e.scope == m.name for e in ep.events))
    return worst, events


FAMILIES: dict[str, str] = {
    "line": "one module: entry stop, 1-3 machine stations (a check at the last one, sometimes), driven outfeed",
    "divert": "one module: entry stop, 0-1 machine stations, a check (an RFID read first, sometimes), "
    "a switch to a driven reject lane",
    "sort": "one module: entry stop, 0-1 machine stations, a tag read at the last stop, a switch set from "
    "the condition the order names (the job's criterion, not a machine's check) to a driven reject lane",
    "cell": "two modules: a process line feeding a pick cell (robot arm, shelf storage), tasks started together",
}


def _prompts_ref(out_dir: Path) -> str:
    """The plant's ``prompts:`` for a plant file written in ``out_dir``: the repository's prompts,
    relative where a relative path exists."""
    try:
        return os.path.relpath(PROMPTS_DIR, Path(out_dir).resolve())
    except ValueError:  # another drive
        return str(PROMPTS_DIR)


def check_generated(gp: GeneratedPlant, out_dir: Path | None = None, max_sim_s: float = 600.0) -> str | None:
    """Why ``gp`` is not a valid plant (it does not load, its scenario or spec is broken, its
    default scenario does not complete with the SOP teacher on the twin), or None."""
    from services.twin_mujoco import ScenarioError, load_scenario
    from shopfloor.dataset.generate import load_spec
    from shopfloor.orchestration.episode import Episode
    from shopfloor.plant.loader import PlantError, load_plant
    from shopfloor.teacher import SopTeacher

    with tempfile.TemporaryDirectory(prefix="procgen-") as tmp:
        where = Path(out_dir) if out_dir is not None else Path(tmp)
        if out_dir is None:
            write_generated(gp, where)
        try:
            loaded = load_plant(where / "plant.yaml")
            sc = load_scenario(where / "scenarios" / "default.yaml", plant=loaded.plant)
            load_spec(where / "generator.yaml")
        except (PlantError, ScenarioError, ValueError) as exc:
            return f"invalid: {str(exc).splitlines()[0]}"
        example = next(ex for ex in loaded.plant.planning_examples if ex.order == sc.order)
        teacher = SopTeacher(loaded, plans={example.order: [t.model_dump() for t in example.tasks]})
        with Episode(loaded, lambda _m: teacher, scenario=sc, seed=0, record=False) as ep:
            result = ep.run(max_sim_s=max_sim_s)
        if result.state != "completed":
            return f"default scenario {result.state}: {result.message}"
        if result.tasks_done != result.tasks_total:
            return f"{result.tasks_done}/{result.tasks_total} tasks done"
    return None


def generate_plant(
    family: str,
    seed: int,
    check: bool = True,
    out_dir: Path | None = None,
    on_attempt: Callable[[int, str], object] | None = None,
    prechecks: float = 0.0,
) -> GeneratedPlant:
    """One plant of ``family`` drawn from ``seed`` (reproducible). With ``check`` (default) it
    loads and its default scenario completes with the SOP teacher on the twin; a draw that
    does not is drawn again from a derived seed (recorded in ``attempts``). ``out_dir``: where
    the files will be written (for the prompts path; default: the repository's ``plants/``
    depth, ``../prompts`` style resolved when written). ``prechecks``: the chance that a
    process machine is preceded by the lab's verify-then-status chain (0: never, the plant
    drawn as without the option)."""
    if family not in FAMILIES:
        from shopfloor.registry import did_you_mean

        raise ValueError(
            f"unknown family {family!r}.{did_you_mean(family, list(FAMILIES))} Known: {', '.join(FAMILIES)}"
        )
    # Drawn (and checked, wherever check_generated puts it) with the absolute prompts folder;
    # write_generated makes it relative to where the plant is written.
    prompts = str(PROMPTS_DIR)
    attempts: list[tuple[int, str]] = []
    for k in range(MAX_ATTEMPTS):
        draw_seed = seed if k == 0 else seed * 1000 + 7919 * k
        try:
            plant_yaml, spec_yaml, scen_yaml, name, facts = _draw(family, draw_seed, prompts, prechecks)
        except _DrawError as exc:
            attempts.append((draw_seed, str(exc)))
            if on_attempt is not None:
                on_attempt(draw_seed, str(exc))
            continue
        gp = GeneratedPlant(family, seed, plant_yaml, spec_yaml, scen_yaml, name, facts=facts)
        why = check_generated(gp) if check else None
        attempts.append((draw_seed, why or "ok"))
        gp.attempts = attempts
        if on_attempt is not None:
            on_attempt(draw_seed, why or "ok")
        if why is None:
            return gp
    raise RuntimeError(
        f"no valid plant of family {family!r} from seed {seed} in {MAX_ATTEMPTS} draws: "
        + "; ".join(f"{s}: {w}" for s, w in attempts)
    )


def write_generated(gp: GeneratedPlant, out_dir: Path) -> Path:
    """Write ``plant.yaml``, ``generator.yaml`` and ``scenarios/default.yaml`` into ``out_dir``
    (the plant's ``prompts:`` pointing at the repository's prompts from there); the plant file."""
    out_dir = Path(out_dir)
    (out_dir / "scenarios").mkdir(parents=True, exist_ok=True)
    text = re.sub(r"(?m)^(  prompts: ).*$", lambda mt: mt.group(1) + _prompts_ref(out_dir), gp.plant_yaml, count=1)
    (out_dir / "plant.yaml").write_text(text, encoding="utf-8")
    (out_dir / "generator.yaml").write_text(gp.generator_yaml, encoding="utf-8")
    (out_dir / "scenarios" / "default.yaml").write_text(gp.scenario_yaml, encoding="utf-8")
    return out_dir / "plant.yaml"
