plant: lab_v2
description: Retrieval from storage; stop_2 of the Storage Station does not open.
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
  conveyor: CV4
  at: BG56
  object:
    id: carrier1
    kind: carrier
faults:
- fault: holder_stuck
  module: storage_station
  component: stop_2
  on_call:
    function: open_stop_2
    n: 1
