"""Which events an agent (or a ``log tail``) sees: S(agent) as a predicate on events."""

from __future__ import annotations

from collections.abc import Callable

from shopfloor.events import Event, subscribed
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import Plant
from shopfloor.registry import UnknownName, did_you_mean

EventFilter = Callable[[Event], bool]


def as_plant(plant: LoadedPlant | Plant) -> Plant:
    return plant.plant if isinstance(plant, LoadedPlant) else plant


def agent_filter(plant: LoadedPlant | Plant, agent: str) -> EventFilter:
    """The predicate of ``agent``'s subscription (own scope: its module's display name).

    Raises :class:`UnknownName` (a ``KeyError``) naming the known agents.
    """
    p = as_plant(plant)
    spec = p.agents.get(agent)
    if spec is None:
        raise UnknownName(
            f"unknown agent {agent!r}.{did_you_mean(agent, list(p.agents))} Known: {', '.join(p.agents) or '(none)'}"
        )
    own = p.modules[spec.module].name if spec.module in p.modules else None
    sub = spec.subscription

    def sees(event: Event) -> bool:
        return subscribed(sub, event, own_scope=own)

    return sees


def scope_filter(plant: LoadedPlant | Plant, scope: str) -> EventFilter:
    """Events of one scope (a module display name or id, or the manager scope)."""
    p = as_plant(plant)
    name: str | None = None
    if scope.strip().lower() == p.plant.manager_scope.lower():
        name = p.plant.manager_scope
    else:
        found = p.module_by_name(scope)
        if found is not None:
            name = found[1].name
    if name is None:
        raise UnknownName(f"unknown scope {scope!r}.{did_you_mean(scope, p.scopes())} Known: {', '.join(p.scopes())}")

    def in_scope(event: Event) -> bool:
        return event.scope == name

    return in_scope


def both(*filters: EventFilter | None) -> EventFilter | None:
    active = [f for f in filters if f is not None]
    if not active:
        return None
    if len(active) == 1:
        return active[0]
    return lambda e: all(f(e) for f in active)
