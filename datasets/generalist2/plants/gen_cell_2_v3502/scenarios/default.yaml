plant: gen_cell_2_v3502
description: Two boards arrive 31 s apart.
seed: 0
order: process and stack two boards of radio module
arrivals:
- t: 0
  module: finishing_lane
  conveyor: B54
  at: 0.05
  object:
    id: board1
    kind: board
    description: radio module board
- t: 31
  module: finishing_lane
  conveyor: B54
  at: 0.05
  object:
    id: board2
    kind: board
    description: radio module board
