plant: gen_cell_1_v1501
variables:
  product:
  - carrots
  - apples
  - onions
  - potatoes
  gap:
  - 26
  - 28
  - 31
  - 36
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 6
  - 13
  - 19
recipes:
- name: one_crate
  weight: 1.0
  order: process and stack one crate of {{ product }}
  plan:
  - module: treatment_bay
    task: process one crate of '{{ product }}'
  - module: stacking_cell
    task: stack the crate onto the pallet
  scenario: |
    plant: gen_cell_1_v1501
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: treatment_bay, conveyor: main_conveyor, at: 0.05, object: {id: crate1, kind: crate, description: '{{ product }} crate'}}
- name: two_crates
  weight: 2.0
  order: process and stack two crates of {{ product }}
  plan:
  - module: treatment_bay
    task: process one crate of '{{ product }}'
  - module: stacking_cell
    task: stack the crate onto the pallet
  - module: treatment_bay
    task: process one crate of '{{ product }}'
  - module: stacking_cell
    task: stack the crate onto the pallet
  scenario: |
    plant: gen_cell_1_v1501
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: treatment_bay, conveyor: main_conveyor, at: 0.05, object: {id: crate1, kind: crate, description: '{{ product }} crate'}}
      - {t: {{ arrival + 1 * gap }}, module: treatment_bay, conveyor: main_conveyor, at: 0.05, object: {id: crate2, kind: crate, description: '{{ product }} crate'}}
- name: three_crates
  weight: 1.0
  order: process and stack three crates of {{ product }}
  plan:
  - module: treatment_bay
    task: process one crate of '{{ product }}'
  - module: stacking_cell
    task: stack the crate onto the pallet
  - module: treatment_bay
    task: process one crate of '{{ product }}'
  - module: stacking_cell
    task: stack the crate onto the pallet
  - module: treatment_bay
    task: process one crate of '{{ product }}'
  - module: stacking_cell
    task: stack the crate onto the pallet
  scenario: |
    plant: gen_cell_1_v1501
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: treatment_bay, conveyor: main_conveyor, at: 0.05, object: {id: crate1, kind: crate, description: '{{ product }} crate'}}
      - {t: {{ arrival + 1 * gap }}, module: treatment_bay, conveyor: main_conveyor, at: 0.05, object: {id: crate2, kind: crate, description: '{{ product }} crate'}}
      - {t: {{ arrival + 2 * gap }}, module: treatment_bay, conveyor: main_conveyor, at: 0.05, object: {id: crate3, kind: crate, description: '{{ product }} crate'}}
- name: two_crates_pallet_part_full
  weight: 1.5
  order: process and stack two crates of {{ product }}
  plan:
  - module: treatment_bay
    task: process one crate of '{{ product }}'
  - module: stacking_cell
    task: stack the crate onto the pallet
  - module: treatment_bay
    task: process one crate of '{{ product }}'
  - module: stacking_cell
    task: stack the crate onto the pallet
  scenario: |
    plant: gen_cell_1_v1501
    inventory:
      - {module: stacking_cell, storage: pallet_66, position: R_20, workpiece: {id: stored_crate1, kind: crate, description: old crate}}
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: treatment_bay, conveyor: main_conveyor, at: 0.05, object: {id: crate1, kind: crate, description: '{{ product }} crate'}}
      - {t: {{ arrival + 1 * gap }}, module: treatment_bay, conveyor: main_conveyor, at: 0.05, object: {id: crate2, kind: crate, description: '{{ product }} crate'}}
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
  module: stacking_cell
  component: picker_67
  t: 0
fault_variables:
  electrical_target:
  - module: treatment_bay
    t: '{{ arrival + power_cut }}'
  - module: stacking_cell
    t: '{{ arrival + power_cut }}'
  holder_stuck_target:
  - module: treatment_bay
    component: stop_f
    on_call:
      function: release_stop_f
      n: 1
  - module: treatment_bay
    component: stop_g
    on_call:
      function: release_stop_g
      n: 1
  - module: treatment_bay
    component: stop_h
    on_call:
      function: release_stop_h
      n: 1
  - module: stacking_cell
    component: stop_j
    on_call:
      function: release_stop_j
      n: 1
  sensor_dead_target:
  - module: treatment_bay
    component: DS58
  - module: treatment_bay
    component: DS59
  - module: treatment_bay
    component: DS60
  - module: treatment_bay
    component: DS61
  - module: stacking_cell
    component: DS62
  machine_fail_target:
  - module: treatment_bay
    component: tag_printer_59
    t: 0
  - module: treatment_bay
    component: wrapper_62
    t: 0
