plant: lab_v5
description: Retrieval from storage; H2 of the Stock Station does not open.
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
  at: B2
  object:
    id: carrier1
    kind: carrier
faults:
- fault: holder_stuck
  module: storage_station
  component: H2
  on_call:
    function: free_H2
    n: 1
