plant: gen_line_5
description: Two panels arrive 32 s apart.
seed: 0
order: process two panels of oak panel
arrivals:
- t: 0
  module: panel_lane
  conveyor: main_conveyor
  at: 0.05
  object:
    id: panel1
    kind: panel
    description: oak panel panel
- t: 32
  module: panel_lane
  conveyor: main_conveyor
  at: 0.05
  object:
    id: panel2
    kind: panel
    description: oak panel panel
