plant: gen_cell_4_v504
variables:
  product:
  - controller board
  - radio module
  - sensor board
  - LED driver
  gap:
  - 27
  - 29
  - 32
  - 37
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 6
  - 13
  - 20
recipes:
- name: one_board
  weight: 1.0
  order: process and stack one board of {{ product }}
  plan:
  - module: treatment_row
    task: process one board of '{{ product }}'
  - module: loading_row
    task: stack the board onto the tray
  scenario: |
    plant: gen_cell_4_v504
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: treatment_row, conveyor: B22, at: 0.05, object: {id: board1, kind: board, description: '{{ product }} board'}}
- name: two_boards
  weight: 2.0
  order: process and stack two boards of {{ product }}
  plan:
  - module: treatment_row
    task: process one board of '{{ product }}'
  - module: loading_row
    task: stack the board onto the tray
  - module: treatment_row
    task: process one board of '{{ product }}'
  - module: loading_row
    task: stack the board onto the tray
  scenario: |
    plant: gen_cell_4_v504
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: treatment_row, conveyor: B22, at: 0.05, object: {id: board1, kind: board, description: '{{ product }} board'}}
      - {t: {{ arrival + 1 * gap }}, module: treatment_row, conveyor: B22, at: 0.05, object: {id: board2, kind: board, description: '{{ product }} board'}}
- name: three_boards
  weight: 1.0
  order: process and stack three boards of {{ product }}
  plan:
  - module: treatment_row
    task: process one board of '{{ product }}'
  - module: loading_row
    task: stack the board onto the tray
  - module: treatment_row
    task: process one board of '{{ product }}'
  - module: loading_row
    task: stack the board onto the tray
  - module: treatment_row
    task: process one board of '{{ product }}'
  - module: loading_row
    task: stack the board onto the tray
  scenario: |
    plant: gen_cell_4_v504
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: treatment_row, conveyor: B22, at: 0.05, object: {id: board1, kind: board, description: '{{ product }} board'}}
      - {t: {{ arrival + 1 * gap }}, module: treatment_row, conveyor: B22, at: 0.05, object: {id: board2, kind: board, description: '{{ product }} board'}}
      - {t: {{ arrival + 2 * gap }}, module: treatment_row, conveyor: B22, at: 0.05, object: {id: board3, kind: board, description: '{{ product }} board'}}
- name: two_boards_tray_part_full
  weight: 1.5
  order: process and stack two boards of {{ product }}
  plan:
  - module: treatment_row
    task: process one board of '{{ product }}'
  - module: loading_row
    task: stack the board onto the tray
  - module: treatment_row
    task: process one board of '{{ product }}'
  - module: loading_row
    task: stack the board onto the tray
  scenario: |
    plant: gen_cell_4_v504
    inventory:
      - {module: loading_row, storage: tray, position: R_20, workpiece: {id: stored_board1, kind: board, description: old board}}
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: treatment_row, conveyor: B22, at: 0.05, object: {id: board1, kind: board, description: '{{ product }} board'}}
      - {t: {{ arrival + 1 * gap }}, module: treatment_row, conveyor: B22, at: 0.05, object: {id: board2, kind: board, description: '{{ product }} board'}}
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
  module: loading_row
  component: arm_33
  t: 0
fault_variables:
  electrical_target:
  - module: treatment_row
    t: '{{ arrival + power_cut }}'
  - module: loading_row
    t: '{{ arrival + power_cut }}'
  holder_stuck_target:
  - module: treatment_row
    component: Q24
    on_call:
      function: lower_Q24
      n: 1
  - module: treatment_row
    component: Q27
    on_call:
      function: lower_Q27
      n: 1
  - module: treatment_row
    component: Q29
    on_call:
      function: lower_Q29
      n: 1
  - module: loading_row
    component: Q32
    on_call:
      function: lower_Q32
      n: 1
  sensor_dead_target:
  - module: treatment_row
    component: EY20
  - module: treatment_row
    component: EY21
  - module: treatment_row
    component: EY22
  - module: treatment_row
    component: EY23
  - module: loading_row
    component: EY24
  machine_fail_target:
  - module: treatment_row
    component: coater_28
    t: 0
  - module: treatment_row
    component: flasher_30
    t: 0
