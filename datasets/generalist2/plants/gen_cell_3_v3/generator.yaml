plant: gen_cell_3_v3
variables:
  product:
  - motor bracket
  - gear cover
  - valve body
  - brake caliper
  gap:
  - 18
  - 20
  - 23
  - 28
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 4
  - 9
  - 13
recipes:
- name: one_casting
  weight: 1.0
  order: process and stack one casting of {{ product }}
  plan:
  - module: finishing_unit
    task: process one casting of '{{ product }}'
  - module: pick_unit
    task: stack the casting onto the pallet
  scenario: |
    plant: gen_cell_3_v3
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: finishing_unit, conveyor: main_track, at: 0.05, object: {id: casting1, kind: casting, description: '{{ product }} casting'}}
- name: two_castings
  weight: 2.0
  order: process and stack two castings of {{ product }}
  plan:
  - module: finishing_unit
    task: process one casting of '{{ product }}'
  - module: pick_unit
    task: stack the casting onto the pallet
  - module: finishing_unit
    task: process one casting of '{{ product }}'
  - module: pick_unit
    task: stack the casting onto the pallet
  scenario: |
    plant: gen_cell_3_v3
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: finishing_unit, conveyor: main_track, at: 0.05, object: {id: casting1, kind: casting, description: '{{ product }} casting'}}
      - {t: {{ arrival + 1 * gap }}, module: finishing_unit, conveyor: main_track, at: 0.05, object: {id: casting2, kind: casting, description: '{{ product }} casting'}}
- name: three_castings
  weight: 1.0
  order: process and stack three castings of {{ product }}
  plan:
  - module: finishing_unit
    task: process one casting of '{{ product }}'
  - module: pick_unit
    task: stack the casting onto the pallet
  - module: finishing_unit
    task: process one casting of '{{ product }}'
  - module: pick_unit
    task: stack the casting onto the pallet
  - module: finishing_unit
    task: process one casting of '{{ product }}'
  - module: pick_unit
    task: stack the casting onto the pallet
  scenario: |
    plant: gen_cell_3_v3
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: finishing_unit, conveyor: main_track, at: 0.05, object: {id: casting1, kind: casting, description: '{{ product }} casting'}}
      - {t: {{ arrival + 1 * gap }}, module: finishing_unit, conveyor: main_track, at: 0.05, object: {id: casting2, kind: casting, description: '{{ product }} casting'}}
      - {t: {{ arrival + 2 * gap }}, module: finishing_unit, conveyor: main_track, at: 0.05, object: {id: casting3, kind: casting, description: '{{ product }} casting'}}
- name: two_castings_pallet_part_full
  weight: 1.5
  order: process and stack two castings of {{ product }}
  plan:
  - module: finishing_unit
    task: process one casting of '{{ product }}'
  - module: pick_unit
    task: stack the casting onto the pallet
  - module: finishing_unit
    task: process one casting of '{{ product }}'
  - module: pick_unit
    task: stack the casting onto the pallet
  scenario: |
    plant: gen_cell_3_v3
    inventory:
      - {module: pick_unit, storage: pallet, position: Z_1, workpiece: {id: stored_casting1, kind: casting, description: old casting}}
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: finishing_unit, conveyor: main_track, at: 0.05, object: {id: casting1, kind: casting, description: '{{ product }} casting'}}
      - {t: {{ arrival + 1 * gap }}, module: finishing_unit, conveyor: main_track, at: 0.05, object: {id: casting2, kind: casting, description: '{{ product }} casting'}}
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
  module: finishing_unit
  component: M34
  t: 0
- fault: arm_pick_fail
  module: pick_unit
  component: robot_arm_39
  t: 0
fault_variables:
  electrical_target:
  - module: finishing_unit
    t: '{{ arrival + power_cut }}'
  - module: pick_unit
    t: '{{ arrival + power_cut }}'
  holder_stuck_target:
  - module: finishing_unit
    component: queue_hold
    on_call:
      function: release_queue_hold
      n: 1
  - module: finishing_unit
    component: quench_hold
    on_call:
      function: release_quench_hold
      n: 1
  - module: pick_unit
    component: grip_hold
    on_call:
      function: release_grip_hold
      n: 1
  sensor_dead_target:
  - module: finishing_unit
    component: PS11
  - module: finishing_unit
    component: PS12
  - module: finishing_unit
    component: PS13
  - module: pick_unit
    component: PS14
