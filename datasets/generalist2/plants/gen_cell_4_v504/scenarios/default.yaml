plant: gen_cell_4_v504
description: Two boards arrive 31 s apart.
seed: 0
order: process and stack two boards of controller board
arrivals:
- t: 0
  module: treatment_row
  conveyor: B22
  at: 0.05
  object:
    id: board1
    kind: board
    description: controller board board
- t: 31
  module: treatment_row
  conveyor: B22
  at: 0.05
  object:
    id: board2
    kind: board
    description: controller board board
