"""The plant as data: models, loader with file:line errors, registries."""
from shopfloor.plant.components import COMPONENT_KINDS, ComponentBase
from shopfloor.plant.effects import EFFECTS, EffectSpec
from shopfloor.plant.faults import FAULTS, FaultKind
from shopfloor.plant.loader import LoadedPlant, PlantError, Problem, load_plant, parse_plant
from shopfloor.plant.models import (
    Agent, Effect, EventRule, Fragment, Function, Module, ObjectKind, Param, Plant, Procedure, SopStep,
    Selector, Stamp, Subscription, Trigger,
)
from shopfloor.plant.triggers import TRIGGERS

__all__ = [
    "COMPONENT_KINDS", "ComponentBase", "EFFECTS", "EffectSpec", "FAULTS", "FaultKind", "LoadedPlant", "PlantError",
    "Problem", "load_plant", "parse_plant", "Agent", "Effect", "EventRule", "Fragment",
    "Function", "Module", "ObjectKind", "Param", "Plant", "Procedure", "SopStep", "Selector", "Stamp", "Subscription", "Trigger",
    "TRIGGERS",
]
