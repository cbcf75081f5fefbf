plant: gen_cell_5_v3505
description: Two panels arrive 25 s apart.
seed: 0
order: process and stack two panels of walnut lid
arrivals:
- t: 0
  module: work_bay
  conveyor: main_belt
  at: 0.05
  object:
    id: panel1
    kind: panel
    description: walnut lid panel
- t: 25
  module: work_bay
  conveyor: main_belt
  at: 0.05
  object:
    id: panel2
    kind: panel
    description: walnut lid panel
