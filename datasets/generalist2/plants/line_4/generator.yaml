plant: gen_line_4
variables:
  product:
  - plum jam
  - grain mustard
  - tomato sauce
  - forest honey
  gap:
  - 36
  - 38
  - 41
  - 46
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 9
  - 18
  - 27
recipes:
- name: one_jar
  weight: 1.0
  order: process one jar of {{ product }}
  plan:
  - module: jar_unit
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_4\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_unit, conveyor: main_conveyor, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n"
- name: two_jars
  weight: 2.0
  order: process two jars of {{ product }}
  plan:
  - module: jar_unit
    task: process one jar of '{{ product }}'
  - module: jar_unit
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_4\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_unit, conveyor: main_conveyor, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_unit,\
    \ conveyor: main_conveyor, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n"
- name: three_jars
  weight: 1.0
  order: process three jars of {{ product }}
  plan:
  - module: jar_unit
    task: process one jar of '{{ product }}'
  - module: jar_unit
    task: process one jar of '{{ product }}'
  - module: jar_unit
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_4\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_unit, conveyor: main_conveyor, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_unit,\
    \ conveyor: main_conveyor, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival\
    \ + 2 * gap }}, module: jar_unit, conveyor: main_conveyor, at: 0.05, object: {id: jar3, kind: jar, description: '{{ product\
    \ }} jar'}}\n"
- name: one_jar_one_bad
  weight: 0.5
  order: process one jar of {{ product }}
  plan:
  - module: jar_unit
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_4\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_unit, conveyor: main_conveyor, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar', data: {reject: [seal_check]}}}\n"
  situation: check_failed
- name: two_jars_one_bad
  weight: 0.5
  order: process two jars of {{ product }}
  plan:
  - module: jar_unit
    task: process one jar of '{{ product }}'
  - module: jar_unit
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_4\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_unit, conveyor: main_conveyor, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_unit,\
    \ conveyor: main_conveyor, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar', data: {reject: [seal_check]}}}\n"
  situation: check_failed
fault_rate: 0.5
unexpected_ratio: 0.3
faults:
- fault: electrical
  module: jar_unit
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
  module: jar_unit
  component: outfeed_conveyor
  on_call:
    function: start_outfeed_conveyor
    n: 1
fault_variables:
  holder_stuck_target:
  - module: jar_unit
    component: infeed_hold
    on_call:
      function: infeed_hold_open
      n: 1
  - module: jar_unit
    component: lid_hold
    on_call:
      function: lid_hold_open
      n: 1
  - module: jar_unit
    component: heat_hold
    on_call:
      function: heat_hold_open
      n: 1
  - module: jar_unit
    component: dosing_hold
    on_call:
      function: dosing_hold_open
      n: 1
  - module: jar_unit
    component: seal_test_hold
    on_call:
      function: seal_test_hold_open
      n: 1
  sensor_dead_target:
  - module: jar_unit
    component: SN64
  - module: jar_unit
    component: SN65
  - module: jar_unit
    component: SN66
  - module: jar_unit
    component: SN67
  - module: jar_unit
    component: SN68
  - module: jar_unit
    component: SN69
  machine_fail_target:
  - module: jar_unit
    component: lidder
    t: 0
  - module: jar_unit
    component: pasteuriser
    t: 0
  - module: jar_unit
    component: doser
    t: 0
