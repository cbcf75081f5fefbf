plant: gen_line_3_v3
variables:
  product:
  - carrots
  - potatoes
  - pears
  - apples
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
- name: one_crate
  weight: 1.0
  order: process one crate of {{ product }}
  plan:
  - module: crate_cell
    task: process one crate of '{{ product }}'
  scenario: |
    plant: gen_line_3_v3
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: crate_cell, conveyor: belt_a, at: 0.05, object: {id: crate1, kind: crate, description: '{{ product }} crate'}}
- name: two_crates
  weight: 2.0
  order: process two crates of {{ product }}
  plan:
  - module: crate_cell
    task: process one crate of '{{ product }}'
  - module: crate_cell
    task: process one crate of '{{ product }}'
  scenario: |
    plant: gen_line_3_v3
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: crate_cell, conveyor: belt_a, at: 0.05, object: {id: crate1, kind: crate, description: '{{ product }} crate'}}
      - {t: {{ arrival + 1 * gap }}, module: crate_cell, conveyor: belt_a, at: 0.05, object: {id: crate2, kind: crate, description: '{{ product }} crate'}}
- name: three_crates
  weight: 1.0
  order: process three crates of {{ product }}
  plan:
  - module: crate_cell
    task: process one crate of '{{ product }}'
  - module: crate_cell
    task: process one crate of '{{ product }}'
  - module: crate_cell
    task: process one crate of '{{ product }}'
  scenario: |
    plant: gen_line_3_v3
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: crate_cell, conveyor: belt_a, at: 0.05, object: {id: crate1, kind: crate, description: '{{ product }} crate'}}
      - {t: {{ arrival + 1 * gap }}, module: crate_cell, conveyor: belt_a, at: 0.05, object: {id: crate2, kind: crate, description: '{{ product }} crate'}}
      - {t: {{ arrival + 2 * gap }}, module: crate_cell, conveyor: belt_a, at: 0.05, object: {id: crate3, kind: crate, description: '{{ product }} crate'}}
- name: one_crate_one_bad
  weight: 0.5
  order: process one crate of {{ product }}
  plan:
  - module: crate_cell
    task: process one crate of '{{ product }}'
  scenario: |
    plant: gen_line_3_v3
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: crate_cell, conveyor: belt_a, at: 0.05, object: {id: crate1, kind: crate, description: '{{ product }} crate', data: {reject: [weight_check]}}}
  situation: check_failed
- name: two_crates_one_bad
  weight: 0.5
  order: process two crates of {{ product }}
  plan:
  - module: crate_cell
    task: process one crate of '{{ product }}'
  - module: crate_cell
    task: process one crate of '{{ product }}'
  scenario: |
    plant: gen_line_3_v3
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: crate_cell, conveyor: belt_a, at: 0.05, object: {id: crate1, kind: crate, description: '{{ product }} crate'}}
      - {t: {{ arrival + 1 * gap }}, module: crate_cell, conveyor: belt_a, at: 0.05, object: {id: crate2, kind: crate, description: '{{ product }} crate', data: {reject: [weight_check]}}}
  situation: check_failed
fault_rate: 0.5
unexpected_ratio: 0.3
faults:
- fault: electrical
  module: crate_cell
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
  module: crate_cell
  component: U22
  t: 0
- fault: conveyor_stuck
  module: crate_cell
  component: outfeed_track
  on_call:
    function: move_outfeed_track
    n: 1
fault_variables:
  holder_stuck_target:
  - module: crate_cell
    component: stop_1
    on_call:
      function: free_buffer_stop
      n: 1
  - module: crate_cell
    component: stop_2
    on_call:
      function: free_wrap_stop
      n: 1
  - module: crate_cell
    component: weighing_stop
    on_call:
      function: free_weighing_stop
      n: 1
  sensor_dead_target:
  - module: crate_cell
    component: S30
  - module: crate_cell
    component: S20
  - module: crate_cell
    component: S10
  - module: crate_cell
    component: S40
