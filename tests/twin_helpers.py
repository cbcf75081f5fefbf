"""Helpers for the twin tests: small scenarios, waiting on observations in simulated time."""

from __future__ import annotations

from services.twin_mujoco import Twin, parse_scenario

LOADED_CARRIER = (
    "{kind: carrier, id: carrier1, carrying: {id: wp1, description: white plastic cylinder, "
    "colour: white, material: plastic, rfid: 'white plastic cylinder, material: plastic'}}"
)


def twin_with(loaded, text: str = "", seed: int = 0, **kw) -> Twin:
    """A twin of ``loaded`` with the scenario body ``text`` (YAML after ``plant:``)."""
    scenario = parse_scenario(f"plant: {loaded.plant.name}\n{text}", "<test scenario>", plant=loaded.plant)
    return Twin(loaded, scenario, seed=seed, **kw)


def carrier_at(module: str, conveyor: str = "C1", at: str = "BG56", t: float = 0.0, loaded: bool = True) -> str:
    obj = LOADED_CARRIER if loaded else "{kind: carrier, id: carrier1}"
    return f"  - {{t: {t}, module: {module}, conveyor: {conveyor}, at: {at}, object: {obj}}}\n"


def edge(module: str, component: str, new: bool = True):
    def pred(o) -> bool:
        return o.type == "state" and o.module == module and o.component == component and o.new == new

    pred.__name__ = f"{component} {'rising' if new else 'falling'}"
    return pred


def outcome(module: str, name: str, outcome_name: str):
    """An Outcome of a function (or component) ``name`` in ``module``."""

    def pred(o) -> bool:
        return (
            o.type == "outcome"
            and o.module == module
            and o.outcome == outcome_name
            and name in (o.function, o.component)
        )

    pred.__name__ = f"{name} {outcome_name}"
    return pred


def until(twin: Twin, pred, within: float = 30.0):
    """The next observation matching ``pred``, running the twin up to ``within`` simulated seconds.

    Observations are consumed in order: one found by an earlier call is not found again,
    and ones already produced (by a call just executed) are looked at first.
    """
    start = twin.now
    mark = getattr(twin, "_test_mark", 0)
    for i in range(mark, len(twin.history)):
        if pred(twin.history[i]):
            twin._test_mark = i + 1
            return twin.history[i]
    twin._test_mark = len(twin.history)
    found = twin.run_for(within, until=pred)
    if found is not None:
        twin._test_mark = next(i for i in range(len(twin.history) - 1, -1, -1) if twin.history[i] is found) + 1
    assert found is not None, (
        f"no '{getattr(pred, '__name__', pred)}' within {within} simulated s "
        f"(from {start - twin.t0:.1f} s after clock start)"
    )
    return found


def call(twin: Twin, text: str, module: str, request_id: str | None = None):
    reply = twin.execute(text, module, request_id)
    assert reply.accepted, f"{text} on {module} was rejected: {reply.error_code}: {reply.message}"
    return reply


def observed(twin: Twin, pred) -> list:
    return [o for o in twin.history if pred(o)]
