plant: gen_divert_103
variables:
  product:
  - pine shelf
  - oak panel
  - walnut lid
  - birch panel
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
- name: one_panel
  weight: 1.0
  order: check one panel of {{ product }}
  plan:
  - module: panel_row
    task: check one panel of '{{ product }}' and send it on if it passes the flatness check
  scenario: "plant: gen_divert_103\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: panel_row, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel'}}\n"
- name: two_panels
  weight: 2.0
  order: check two panels of {{ product }}
  plan:
  - module: panel_row
    task: check one panel of '{{ product }}' and send it on if it passes the flatness check
  - module: panel_row
    task: check one panel of '{{ product }}' and send it on if it passes the flatness check
  scenario: "plant: gen_divert_103\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: panel_row, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel'}}\n  - {t: {{ arrival + 1 * gap }}, module:\
    \ panel_row, conveyor: main_conveyor, at: 0.05, object: {id: panel2, kind: panel, description: '{{ product }} panel'}}\n"
- name: three_panels
  weight: 1.0
  order: check three panels of {{ product }}
  plan:
  - module: panel_row
    task: check one panel of '{{ product }}' and send it on if it passes the flatness check
  - module: panel_row
    task: check one panel of '{{ product }}' and send it on if it passes the flatness check
  - module: panel_row
    task: check one panel of '{{ product }}' and send it on if it passes the flatness check
  scenario: "plant: gen_divert_103\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: panel_row, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel'}}\n  - {t: {{ arrival + 1 * gap }}, module:\
    \ panel_row, conveyor: main_conveyor, at: 0.05, object: {id: panel2, kind: panel, description: '{{ product }} panel'}}\n\
    \  - {t: {{ arrival + 2 * gap }}, module: panel_row, conveyor: main_conveyor, at: 0.05, object: {id: panel3, kind: panel,\
    \ description: '{{ product }} panel'}}\n"
- name: one_panel_one_bad
  weight: 1.5
  order: check one panel of {{ product }}
  plan:
  - module: panel_row
    task: check one panel of '{{ product }}' and send it on if it passes the flatness check
  scenario: "plant: gen_divert_103\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: panel_row, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel', data: {reject: [flatness_check]}}}\n"
- name: two_panels_one_bad
  weight: 1.5
  order: check two panels of {{ product }}
  plan:
  - module: panel_row
    task: check one panel of '{{ product }}' and send it on if it passes the flatness check
  - module: panel_row
    task: check one panel of '{{ product }}' and send it on if it passes the flatness check
  scenario: "plant: gen_divert_103\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: panel_row, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: panel1, kind: panel, description: '{{ product }} panel'}}\n  - {t: {{ arrival + 1 * gap }}, module:\
    \ panel_row, conveyor: main_conveyor, at: 0.05, object: {id: panel2, kind: panel, description: '{{ product }} panel',\
    \ data: {reject: [flatness_check]}}}\n"
fault_rate: 0.5
unexpected_ratio: 0.3
faults:
- fault: electrical
  module: panel_row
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
  module: panel_row
  component: router_65
  t: 0
- fault: conveyor_stuck
  module: panel_row
  component: reject_conveyor
  on_call:
    function: move_reject_conveyor
    n: 1
- fault: switch_stuck
  module: panel_row
  component: pusher
  on_call:
    function: switch_pusher
    n: 1
fault_variables:
  holder_stuck_target:
  - module: panel_row
    component: T60
    on_call:
      function: drop_T60
      n: 1
  - module: panel_row
    component: T63
    on_call:
      function: drop_T63
      n: 1
  - module: panel_row
    component: T66
    on_call:
      function: drop_T66
      n: 1
  sensor_dead_target:
  - module: panel_row
    component: SN71
  - module: panel_row
    component: SN72
  - module: panel_row
    component: SN73
  - module: panel_row
    component: SN74
  - module: panel_row
    component: SN75
