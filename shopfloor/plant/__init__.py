"""The plant as data: models and registries.

The loader (``shopfloor.plant.loader``: ``load_plant``, ``PlantError``) is imported from its
module, not from here: it depends on ``shopfloor.calls``, which depends on these models.
"""

from shopfloor.plant.components import COMPONENT_KINDS, ComponentBase
from shopfloor.plant.effects import EFFECTS, EffectSpec
from shopfloor.plant.faults import FAULTS, FaultKind
from shopfloor.plant.models import (
    Agent,
    Effect,
    EventRule,
    Fragment,
    Function,
    Module,
    ObjectKind,
    Param,
    Plant,
    Procedure,
    Selector,
    SopStep,
    Stamp,
    Subscription,
    Trigger,
)
from shopfloor.plant.triggers import TRIGGERS

__all__ = [
    "COMPONENT_KINDS",
    "ComponentBase",
    "EFFECTS",
    "EffectSpec",
    "FAULTS",
    "FaultKind",
    "Agent",
    "Effect",
    "EventRule",
    "Fragment",
    "Function",
    "Module",
    "ObjectKind",
    "Param",
    "Plant",
    "Procedure",
    "SopStep",
    "Selector",
    "Stamp",
    "Subscription",
    "Trigger",
    "TRIGGERS",
]
