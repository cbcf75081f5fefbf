plant: gen_cell_6
description: Two panels arrive 23 s apart.
seed: 0
order: process and stack two panels of birch panel
arrivals:
- t: 0
  module: work_bay
  conveyor: conv_54
  at: 0.05
  object:
    id: panel1
    kind: panel
    description: birch panel panel
- t: 23
  module: work_bay
  conveyor: conv_54
  at: 0.05
  object:
    id: panel2
    kind: panel
    description: birch panel panel
