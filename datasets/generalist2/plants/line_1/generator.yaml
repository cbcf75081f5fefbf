plant: gen_line_1
variables:
  product:
  - grain mustard
  - plum jam
  - forest honey
  - tomato sauce
  gap:
  - 25
  - 27
  - 30
  - 35
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 6
  - 12
  - 18
recipes:
- name: one_jar
  weight: 1.0
  order: process one jar of {{ product }}
  plan:
  - module: jar_line
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_1\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: main_belt, at: 0.05,\
    \ object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n"
- name: two_jars
  weight: 2.0
  order: process two jars of {{ product }}
  plan:
  - module: jar_line
    task: process one jar of '{{ product }}'
  - module: jar_line
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_1\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: main_belt, at: 0.05,\
    \ object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_line,\
    \ conveyor: main_belt, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n"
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
  scenario: "plant: gen_line_1\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: main_belt, at: 0.05,\
    \ object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_line,\
    \ conveyor: main_belt, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival\
    \ + 2 * gap }}, module: jar_line, conveyor: main_belt, at: 0.05, object: {id: jar3, kind: jar, description: '{{ product\
    \ }} jar'}}\n"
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
  module: jar_line
  component: M37
  t: 0
- fault: conveyor_stuck
  module: jar_line
  component: outfeed_belt
  on_call:
    function: outfeed_belt_run
    n: 1
fault_variables:
  holder_stuck_target:
  - module: jar_line
    component: stop_d
    on_call:
      function: lower_stop_d
      n: 1
  - module: jar_line
    component: stop_e
    on_call:
      function: lower_stop_e
      n: 1
  sensor_dead_target:
  - module: jar_line
    component: SN13
  - module: jar_line
    component: SN14
  - module: jar_line
    component: SN15
