plant: gen_line_6
variables:
  product:
  - tomato sauce
  - forest honey
  - grain mustard
  - apricot jam
  gap:
  - 22
  - 24
  - 27
  - 32
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 5
  - 11
  - 16
recipes:
- name: one_jar
  weight: 1.0
  order: process one jar of {{ product }}
  plan:
  - module: jar_line
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_6\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: B15, at: 0.05, object:\
    \ {id: jar1, kind: jar, description: '{{ product }} jar'}}\n"
- name: two_jars
  weight: 2.0
  order: process two jars of {{ product }}
  plan:
  - module: jar_line
    task: process one jar of '{{ product }}'
  - module: jar_line
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_6\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: B15, at: 0.05, object:\
    \ {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_line, conveyor:\
    \ B15, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n"
- name: three_jars
  weight: 1.0
  order: process three jars of {{ product }}
  plan:
  - module: jar_line
    task: process one jar of '{{ product }}'
  - module: jar_line
    task: process one jar of '{{ product }}'
  - module: jar_line
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_6\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: B15, at: 0.05, object:\
    \ {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_line, conveyor:\
    \ B15, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 2 * gap }}, module:\
    \ jar_line, conveyor: B15, at: 0.05, object: {id: jar3, kind: jar, description: '{{ product }} jar'}}\n"
- name: one_jar_one_bad
  weight: 0.5
  order: process one jar of {{ product }}
  plan:
  - module: jar_line
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_6\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: B15, at: 0.05, object:\
    \ {id: jar1, kind: jar, description: '{{ product }} jar', data: {reject: [level_check]}}}\n"
  situation: check_failed
- name: two_jars_one_bad
  weight: 0.5
  order: process two jars of {{ product }}
  plan:
  - module: jar_line
    task: process one jar of '{{ product }}'
  - module: jar_line
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_6\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: B15, at: 0.05, object:\
    \ {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_line, conveyor:\
    \ B15, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar', data: {reject: [level_check]}}}\n"
  situation: check_failed
fault_rate: 0.5
unexpected_ratio: 0.3
faults:
- fault: electrical
  module: jar_line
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
  module: jar_line
  component: B32
  on_call:
    function: move_B32
    n: 1
fault_variables:
  holder_stuck_target:
  - module: jar_line
    component: intake_hold
    on_call:
      function: lower_intake_hold
      n: 1
  - module: jar_line
    component: heat_hold
    on_call:
      function: lower_heat_hold
      n: 1
  - module: jar_line
    component: lid_hold
    on_call:
      function: lower_lid_hold
      n: 1
  - module: jar_line
    component: level_check_hold
    on_call:
      function: lower_level_check_hold
      n: 1
  sensor_dead_target:
  - module: jar_line
    component: PR61
  - module: jar_line
    component: PR62
  - module: jar_line
    component: PR63
  - module: jar_line
    component: PR64
  - module: jar_line
    component: PR65
  machine_fail_target:
  - module: jar_line
    component: pasteuriser_23
    t: 0
  - module: jar_line
    component: lidder_27
    t: 0
