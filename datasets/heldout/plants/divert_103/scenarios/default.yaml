plant: gen_divert_103
description: Two panels arrive 29 s apart; the second one fails the check.
seed: 0
order: check two panels of pine shelf
arrivals:
- t: 0
  module: panel_row
  conveyor: main_conveyor
  at: 0.05
  object:
    id: panel1
    kind: panel
    description: pine shelf panel
- t: 29
  module: panel_row
  conveyor: main_conveyor
  at: 0.05
  object:
    id: panel2
    kind: panel
    description: pine shelf panel
    data:
      reject:
      - flatness_check
