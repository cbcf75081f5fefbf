plant: lab_v4
description: Retrieval from storage; HD103 of the Stock Workstation does not open.
seed: 0
order: take a white plastic cylinder out of storage, inspect it, drill it, paint it red with a triangle and bring it to me
inventory:
- module: storage_station
  position: A_13
  workpiece:
    id: wp_white_cylinder
    description: white plastic cylinder
    colour: white
    material: plastic
    shape: cylinder
arrivals:
- t: 23
  module: storage_station
  conveyor: belt_d
  at: PX21
  object:
    id: carrier1
    kind: carrier
faults:
- fault: holder_stuck
  module: storage_station
  component: HD103
  on_call:
    function: open_HD103
    n: 1
