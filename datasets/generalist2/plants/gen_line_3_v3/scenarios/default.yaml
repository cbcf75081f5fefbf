plant: gen_line_3_v3
description: Two crates arrive 21 s apart.
seed: 0
order: process two crates of carrots
arrivals:
- t: 0
  module: crate_cell
  conveyor: belt_a
  at: 0.05
  object:
    id: crate1
    kind: crate
    description: carrots crate
- t: 21
  module: crate_cell
  conveyor: belt_a
  at: 0.05
  object:
    id: crate2
    kind: crate
    description: carrots crate
