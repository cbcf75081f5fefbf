plant: gen_cell_1_v1501
description: Two crates arrive 26 s apart.
seed: 0
order: process and stack two crates of carrots
arrivals:
- t: 0
  module: treatment_bay
  conveyor: main_conveyor
  at: 0.05
  object:
    id: crate1
    kind: crate
    description: carrots crate
- t: 26
  module: treatment_bay
  conveyor: main_conveyor
  at: 0.05
  object:
    id: crate2
    kind: crate
    description: carrots crate
