"""Component kinds of a plant module.

Each kind is a pydantic model chosen by its ``kind:`` name. ``COMPONENT_KINDS`` is the
registry the twin and the observer extend with their own behaviour for each kind.
Coordinates are metres in the module's local frame (see ``Module.origin``).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from shopfloor.registry import Registry

Vec2 = tuple[float, float]
#: Shapes of the objects that move through the plant (a tray is a flat carrier).
ShapeName = Literal["cylinder", "box", "cube", "tray"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ComponentBase(_Strict):
    id: str = Field(description="Identifier used in events and functions, e.g. 'C1', 'PE1'.")
    description: str = Field(description="One or two sentences for the operator prompt.")
    group: str | None = Field(
        default=None, description="Prompt grouping (conveyors, sensors, actuators...); defaults by kind."
    )

    @property
    def references(self) -> dict[str, str]:
        """Fields that name another component of the module (checked at load)."""
        return {}


class Conveyor(ComponentBase):
    kind: Literal["conveyor"]
    start: Vec2 = Field(description="Infeed end, local frame (m).")
    end: Vec2 = Field(description="Outlet end, local frame (m).")
    speed: float = Field(0.1, gt=0, description="Belt speed (m/s).")
    width: float = Field(0.06, gt=0)
    height: float = Field(0.1, gt=0, description="Belt surface height (m).")
    feeds: str | None = Field(None, description="Conveyor that receives objects leaving the outlet.")
    feeds_at: float | None = Field(None, description="Distance along `feeds` where objects arrive (m).")

    @property
    def references(self) -> dict[str, str]:
        return {"feeds": self.feeds} if self.feeds else {}


class _OnConveyor(ComponentBase):
    conveyor: str = Field(description="Conveyor this component sits on.")
    at: float = Field(ge=0, description="Distance from the conveyor's infeed (m).")

    @property
    def references(self) -> dict[str, str]:
        return {"conveyor": self.conveyor}


class ProximitySensor(_OnConveyor):
    kind: Literal["proximity_sensor"]
    range: float = Field(0.02, gt=0, description="Half-width of the detection zone (m).")


class Holder(_OnConveyor):
    kind: Literal["holder"]
    release_time: float = Field(3.0, gt=0, description="How long a release keeps it open (s).")


class Switch(_OnConveyor):
    kind: Literal["switch"]
    divert_to: str = Field(description="Conveyor that receives diverted objects.")
    divert_at: float = Field(0.0, ge=0, description="Distance along `divert_to` where they arrive (m).")
    diverting: list[str] = Field(
        default_factory=list,
        description="Values of its setting function's argument that divert objects to `divert_to`, e.g. [reject].",
    )
    passing: list[str] = Field(
        default_factory=list,
        description="Values that let objects pass straight on, e.g. [pass]. Every value "
        "a function may set must be in one of the two lists.",
    )

    @model_validator(mode="after")
    def _disjoint(self) -> Switch:
        both = sorted(set(self.diverting) & set(self.passing))
        if both:
            raise ValueError(f"{', '.join(map(repr, both))} cannot both divert and pass")
        return self

    @property
    def references(self) -> dict[str, str]:
        return {"conveyor": self.conveyor, "divert_to": self.divert_to}


class RfidReader(_OnConveyor):
    kind: Literal["rfid_reader"]
    read_time: float = Field(0.5, ge=0)


class ArmPosition(_Strict):
    """A named place an arm reaches besides its storage's slots."""

    holder: str = Field(description="Holder where objects are picked (the top one) and placed (onto a carrier).")


class RobotArm(ComponentBase):
    kind: Literal["robot_arm"]
    base: Vec2
    reach: float = Field(0.6, gt=0)
    pick_time: float = Field(2.0, gt=0)
    place_time: float = Field(1.0, gt=0)
    reset_time: float = Field(2.0, gt=0)
    grip_time: float = Field(1.0, gt=0, description="Time to close the gripper once at the position (s).")
    storage: str = Field(description="Shelf storage it serves (its slots are positions too).")
    positions: dict[str, ArmPosition] = Field(
        default_factory=dict,
        description="Named positions other than the storage's slots, e.g. {carrier: {holder: H2}}.",
    )

    @property
    def references(self) -> dict[str, str]:
        return {"storage": self.storage, **{f"positions.{n}.holder": p.holder for n, p in self.positions.items()}}


class ShelfStorage(ComponentBase):
    kind: Literal["shelf_storage"]
    origin: Vec2
    rows: list[str] = Field(min_length=1, description="Row letters, e.g. ['A', 'B'].")
    columns: list[int] = Field(min_length=1, description="Column numbers, e.g. [11, 12, 13].")
    pitch: float = Field(0.08, gt=0)

    def shelf_ids(self) -> list[str]:
        return [f"{r}_{c}" for r in self.rows for c in self.columns]


class ProcessMachine(ComponentBase):
    kind: Literal["process_machine"]
    process: str = Field(description="What it does: inspection, cnc, painting, ...")
    holder: str = Field(description="Holder where the workpiece is processed or loaded from.")
    position: Vec2
    duration: float = Field(5.0, gt=0, description="Process time (s).")
    load_time: float = Field(2.0, gt=0)

    @property
    def references(self) -> dict[str, str]:
        return {"holder": self.holder}


class MobileRobot(ComponentBase):
    kind: Literal["mobile_robot"]
    speed: float = Field(0.5, gt=0, description="Travel speed (m/s).")
    home: Vec2 = (0.0, 0.0)
    load_time: float = Field(2.0, gt=0)
    unload_time: float = Field(2.0, gt=0)
    destinations: dict[str, Vec2] = Field(
        default_factory=dict, description="Named places other than station docks, e.g. user."
    )
    load_from: str | None = Field(
        None,
        description="Conveyor id (in every station) at whose outlet end the robot docks to load; "
        "default: the conveyor a switch diverts to.",
    )
    unload_to: str | None = Field(
        None,
        description="Conveyor id (in every station) at whose infeed end the robot docks to unload; "
        "default: a conveyor no other conveyor feeds that joins another one part-way.",
    )


Component = Annotated[
    Conveyor | ProximitySensor | Holder | Switch | RfidReader | RobotArm | ShelfStorage | ProcessMachine | MobileRobot,
    Field(discriminator="kind"),
]

COMPONENT_KINDS: Registry[type[ComponentBase]] = Registry("component kind")
for _cls in (
    Conveyor,
    ProximitySensor,
    Holder,
    Switch,
    RfidReader,
    RobotArm,
    ShelfStorage,
    ProcessMachine,
    MobileRobot,
):
    COMPONENT_KINDS.add(_cls.model_fields["kind"].annotation.__args__[0], _cls)

DEFAULT_GROUPS = {
    "conveyor": "conveyors",
    "proximity_sensor": "sensors",
    "rfid_reader": "sensors",
    "holder": "actuators",
    "switch": "actuators",
    "robot_arm": "machines",
    "shelf_storage": "machines",
    "process_machine": "machines",
    "mobile_robot": "machines",
}
