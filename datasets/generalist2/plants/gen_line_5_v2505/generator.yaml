plant: gen_line_5_v2505
variables:
  product:
  - oak panel
  - ash door
  - pine shelf
  - birch panel
  gap:
  - 32
  - 34
  - 37
  - 42
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 8
  - 16
  - 24
recipes:
- name: one_panel
  weight: 1.0
  order: process one panel of {{ product }}
  plan:
  - module: panel_lane
    task: process one panel of '{{ product }}'
  scenario: |
    plant: gen_line_5_v2505
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: panel_lane, conveyor: main_conveyor, at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel'}}
- name: two_panels
  weight: 2.0
  order: process two panels of {{ product }}
  plan:
  - module: panel_lane
    task: process one panel of '{{ product }}'
  - module: panel_lane
    task: process one panel of '{{ product }}'
  scenario: |
    plant: gen_line_5_v2505
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: panel_lane, conveyor: main_conveyor, at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel'}}
      - {t: {{ arrival + 1 * gap }}, module: panel_lane, conveyor: main_conveyor, at: 0.05, object: {id: panel2, kind: panel, description: '{{ product }} panel'}}
- name: three_panels
  weight: 1.0
  order: process three panels of {{ product }}
  plan:
  - module: panel_lane
    task: process one panel of '{{ product }}'
  - module: panel_lane
    task: process one panel of '{{ product }}'
  - module: panel_lane
    task: process one panel of '{{ product }}'
  scenario: |
    plant: gen_line_5_v2505
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: panel_lane, conveyor: main_conveyor, at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel'}}
      - {t: {{ arrival + 1 * gap }}, module: panel_lane, conveyor: main_conveyor, at: 0.05, object: {id: panel2, kind: panel, description: '{{ product }} panel'}}
      - {t: {{ arrival + 2 * gap }}, module: panel_lane, conveyor: main_conveyor, at: 0.05, object: {id: panel3, kind: panel, description: '{{ product }} panel'}}
- name: one_panel_one_bad
  weight: 0.5
  order: process one panel of {{ product }}
  plan:
  - module: panel_lane
    task: process one panel of '{{ product }}'
  scenario: |
    plant: gen_line_5_v2505
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: panel_lane, conveyor: main_conveyor, at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel', data: {reject: [moisture_check]}}}
  situation: check_failed
- name: two_panels_one_bad
  weight: 0.5
  order: process two panels of {{ product }}
  plan:
  - module: panel_lane
    task: process one panel of '{{ product }}'
  - module: panel_lane
    task: process one panel of '{{ product }}'
  scenario: |
    plant: gen_line_5_v2505
    arrivals:
      - {t: {{ arrival + 0 * gap }}, module: panel_lane, conveyor: main_conveyor, at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel'}}
      - {t: {{ arrival + 1 * gap }}, module: panel_lane, conveyor: main_conveyor, at: 0.05, object: {id: panel2, kind: panel, description: '{{ product }} panel', data: {reject: [moisture_check]}}}
  situation: check_failed
fault_rate: 0.5
unexpected_ratio: 0.3
faults:
- fault: electrical
  module: panel_lane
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
- fault: conveyor_stuck
  module: panel_lane
  component: outfeed_conveyor
  on_call:
    function: start_outfeed_conveyor
    n: 1
fault_variables:
  holder_stuck_target:
  - module: panel_lane
    component: inlet_hold
    on_call:
      function: inlet_hold_open
      n: 1
  - module: panel_lane
    component: sanding_hold
    on_call:
      function: sanding_hold_open
      n: 1
  - module: panel_lane
    component: spray_hold
    on_call:
      function: spray_hold_open
      n: 1
  - module: panel_lane
    component: router_hold
    on_call:
      function: router_hold_open
      n: 1
  - module: panel_lane
    component: moisture_test_hold
    on_call:
      function: moisture_test_hold_open
      n: 1
  sensor_dead_target:
  - module: panel_lane
    component: LB38
  - module: panel_lane
    component: LB39
  - module: panel_lane
    component: LB40
  - module: panel_lane
    component: LB41
  - module: panel_lane
    component: LB42
  - module: panel_lane
    component: LB43
  machine_fail_target:
  - module: panel_lane
    component: M32
    t: 0
  - module: panel_lane
    component: M36
    t: 0
  - module: panel_lane
    component: M40
    t: 0
