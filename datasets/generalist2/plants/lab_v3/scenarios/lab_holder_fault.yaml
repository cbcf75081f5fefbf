plant: lab_v3
description: Retrieval from storage; stop_101 of the Depot Cell does not open.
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
  conveyor: K1
  at: BG56
  object:
    id: carrier1
    kind: carrier
faults:
- fault: holder_stuck
  module: storage_station
  component: stop_101
  on_call:
    function: release_holder_stop_101
    n: 1
