plant: gen_cell_2_v3502
variables:
  product:
  - radio module
  - controller board
  - LED driver
  - sensor board
  gap:
  - 31
  - 33
  - 36
  - 41
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 7
  - 15
  - 23
recipes:
- name: one_board
  weight: 1.0
  order: process and stack one board of {{ product }}
  plan:
  - module: finishing_lane
    task: process one board of '{{ product }}'
  - module: packing_bay
    task: stack the board onto the magazine
  scenario: |
    plant: gen_cell_2_v3502
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: finishing_lane, conveyor: B54, at: 0.05, object: {id: board1, kind: board, description: '{{ product }} board'}}
- name: two_boards
  weight: 2.0
  order: process and stack two boards of {{ product }}
  plan:
  - module: finishing_lane
    task: process one board of '{{ product }}'
  - module: packing_bay
    task: stack the board onto the magazine
  - module: finishing_lane
    task: process one board of '{{ product }}'
  - module: packing_bay
    task: stack the board onto the magazine
  scenario: |
    plant: gen_cell_2_v3502
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: finishing_lane, conveyor: B54, at: 0.05, object: {id: board1, kind: board, description: '{{ product }} board'}}
      - {t: {{ arrival + 1 * gap }}, module: finishing_lane, conveyor: B54, at: 0.05, object: {id: board2, kind: board, description: '{{ product }} board'}}
- name: three_boards
  weight: 1.0
  order: process and stack three boards of {{ product }}
  plan:
  - module: finishing_lane
    task: process one board of '{{ product }}'
  - module: packing_bay
    task: stack the board onto the magazine
  - module: finishing_lane
    task: process one board of '{{ product }}'
  - module: packing_bay
    task: stack the board onto the magazine
  - module: finishing_lane
    task: process one board of '{{ product }}'
  - module: packing_bay
    task: stack the board onto the magazine
  scenario: |
    plant: gen_cell_2_v3502
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: finishing_lane, conveyor: B54, at: 0.05, object: {id: board1, kind: board, description: '{{ product }} board'}}
      - {t: {{ arrival + 1 * gap }}, module: finishing_lane, conveyor: B54, at: 0.05, object: {id: board2, kind: board, description: '{{ product }} board'}}
      - {t: {{ arrival + 2 * gap }}, module: finishing_lane, conveyor: B54, at: 0.05, object: {id: board3, kind: board, description: '{{ product }} board'}}
- name: two_boards_magazine_part_full
  weight: 1.5
  order: process and stack two boards of {{ product }}
  plan:
  - module: finishing_lane
    task: process one board of '{{ product }}'
  - module: packing_bay
    task: stack the board onto the magazine
  - module: finishing_lane
    task: process one board of '{{ product }}'
  - module: packing_bay
    task: stack the board onto the magazine
  scenario: |
    plant: gen_cell_2_v3502
    inventory:
      - {module: packing_bay, storage: magazine, position: W_10, workpiece: {id: stored_board1, kind: board, description: old board}}
      - {module: packing_bay, storage: magazine, position: W_11, workpiece: {id: stored_board2, kind: board, description: old board}}
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: finishing_lane, conveyor: B54, at: 0.05, object: {id: board1, kind: board, description: '{{ product }} board'}}
      - {t: {{ arrival + 1 * gap }}, module: finishing_lane, conveyor: B54, at: 0.05, object: {id: board2, kind: board, description: '{{ product }} board'}}
fault_rate: 0.5
unexpected_ratio: 0.3
faults:
- fault: electrical
  module: '{{ electrical_target.module }}'
  t: '{{ arrival + power_cut }}'
- fault: holder_stuck
  module: '{{ holder_stuck_target.module }}'
  component: '{{ holder_stuck_target.component }}'
  on_call:
    function: '{{ holder_stuck_target.on_call.function }}'
    n: 1
- fault: sensor_dead
  module: '{{ sensor_dead_target.module }}'
  component: '{{ sensor_dead_target.component }}'
- fault: machine_fail
  module: '{{ machine_fail_target.module }}'
  component: '{{ machine_fail_target.component }}'
  t: 0
- fault: arm_pick_fail
  module: packing_bay
  component: robot_arm_65
  t: 0
fault_variables:
  electrical_target:
  - module: finishing_lane
    t: '{{ arrival + power_cut }}'
  - module: packing_bay
    t: '{{ arrival + power_cut }}'
  holder_stuck_target:
  - module: finishing_lane
    component: Q56
    on_call:
      function: open_Q56
      n: 1
  - module: finishing_lane
    component: Q57
    on_call:
      function: open_Q57
      n: 1
  - module: finishing_lane
    component: Q60
    on_call:
      function: open_Q60
      n: 1
  - module: packing_bay
    component: Q64
    on_call:
      function: open_Q64
      n: 1
  sensor_dead_target:
  - module: finishing_lane
    component: EY30
  - module: finishing_lane
    component: EY31
  - module: finishing_lane
    component: EY32
  - module: finishing_lane
    component: EY33
  - module: packing_bay
    component: EY34
  machine_fail_target:
  - module: finishing_lane
    component: M58
    t: 0
  - module: finishing_lane
    component: M63
    t: 0
