plant: gen_cell_3_v3
description: Two castings arrive 20 s apart.
seed: 0
order: process and stack two castings of motor bracket
arrivals:
- t: 0
  module: finishing_unit
  conveyor: main_track
  at: 0.05
  object:
    id: casting1
    kind: casting
    description: motor bracket casting
- t: 20
  module: finishing_unit
  conveyor: main_track
  at: 0.05
  object:
    id: casting2
    kind: casting
    description: motor bracket casting
