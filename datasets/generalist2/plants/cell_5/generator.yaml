plant: gen_cell_5
variables:
  product:
  - walnut lid
  - ash door
  - birch panel
  - oak panel
  gap:
  - 21
  - 23
  - 26
  - 31
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 5
  - 10
  - 15
recipes:
- name: one_panel
  weight: 1.0
  order: process and stack one panel of {{ product }}
  plan:
  - module: work_bay
    task: process one panel of '{{ product }}'
  - module: stacking_bay
    task: stack the panel onto the rack
  scenario: "plant: gen_cell_5\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: work_bay, conveyor: main_belt, at: 0.05,\
    \ object: {id: panel1, kind: panel, description: '{{ product }} panel'}}\n"
- name: two_panels
  weight: 2.0
  order: process and stack two panels of {{ product }}
  plan:
  - module: work_bay
    task: process one panel of '{{ product }}'
  - module: stacking_bay
    task: stack the panel onto the rack
  - module: work_bay
    task: process one panel of '{{ product }}'
  - module: stacking_bay
    task: stack the panel onto the rack
  scenario: "plant: gen_cell_5\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: work_bay, conveyor: main_belt, at: 0.05,\
    \ object: {id: panel1, kind: panel, description: '{{ product }} panel'}}\n  - {t: {{ arrival + 1 * gap }}, module: work_bay,\
    \ conveyor: main_belt, at: 0.05, object: {id: panel2, kind: panel, description: '{{ product }} panel'}}\n"
- name: three_panels
  weight: 1.0
  order: process and stack three panels of {{ product }}
  plan:
  - module: work_bay
    task: process one panel of '{{ product }}'
  - module: stacking_bay
    task: stack the panel onto the rack
  - module: work_bay
    task: process one panel of '{{ product }}'
  - module: stacking_bay
    task: stack the panel onto the rack
  - module: work_bay
    task: process one panel of '{{ product }}'
  - module: stacking_bay
    task: stack the panel onto the rack
  scenario: "plant: gen_cell_5\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: work_bay, conveyor: main_belt, at: 0.05,\
    \ object: {id: panel1, kind: panel, description: '{{ product }} panel'}}\n  - {t: {{ arrival + 1 * gap }}, module: work_bay,\
    \ conveyor: main_belt, at: 0.05, object: {id: panel2, kind: panel, description: '{{ product }} panel'}}\n  - {t: {{ arrival\
    \ + 2 * gap }}, module: work_bay, conveyor: main_belt, at: 0.05, object: {id: panel3, kind: panel, description: '{{ product\
    \ }} panel'}}\n"
- name: two_panels_rack_part_full
  weight: 1.5
  order: process and stack two panels of {{ product }}
  plan:
  - module: work_bay
    task: process one panel of '{{ product }}'
  - module: stacking_bay
    task: stack the panel onto the rack
  - module: work_bay
    task: process one panel of '{{ product }}'
  - module: stacking_bay
    task: stack the panel onto the rack
  scenario: "plant: gen_cell_5\ninventory:\n  - {module: stacking_bay, storage: rack, position: M_10, workpiece: {id: stored_panel1,\
    \ kind: panel, description: old panel}}\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: work_bay, conveyor: main_belt,\
    \ at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel'}}\n  - {t: {{ arrival + 1 * gap }}, module:\
    \ work_bay, conveyor: main_belt, at: 0.05, object: {id: panel2, kind: panel, description: '{{ product }} panel'}}\n"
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
  module: work_bay
  component: sprayer_24
  t: 0
- fault: arm_pick_fail
  module: stacking_bay
  component: robot_arm_28
  t: 0
fault_variables:
  electrical_target:
  - module: work_bay
    t: '{{ arrival + power_cut }}'
  - module: stacking_bay
    t: '{{ arrival + power_cut }}'
  holder_stuck_target:
  - module: work_bay
    component: stop_c
    on_call:
      function: drop_stop_c
      n: 1
  - module: work_bay
    component: stop_d
    on_call:
      function: drop_stop_d
      n: 1
  - module: stacking_bay
    component: stop_e
    on_call:
      function: drop_stop_e
      n: 1
  sensor_dead_target:
  - module: work_bay
    component: SN54
  - module: work_bay
    component: SN55
  - module: work_bay
    component: SN56
  - module: stacking_bay
    component: SN57
