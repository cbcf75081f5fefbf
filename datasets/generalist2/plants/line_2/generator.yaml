plant: gen_line_2
variables:
  product:
  - grain mustard
  - pickled beets
  - plum jam
  - tomato sauce
  gap:
  - 45
  - 47
  - 50
  - 55
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 11
  - 22
  - 33
recipes:
- name: one_jar
  weight: 1.0
  order: process one jar of {{ product }}
  plan:
  - module: jar_cell
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_2\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_cell, conveyor: main_track, at: 0.05,\
    \ object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n"
- name: two_jars
  weight: 2.0
  order: process two jars of {{ product }}
  plan:
  - module: jar_cell
    task: process one jar of '{{ product }}'
  - module: jar_cell
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_2\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_cell, conveyor: main_track, at: 0.05,\
    \ object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_cell,\
    \ conveyor: main_track, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n"
- name: three_jars
  weight: 1.0
  order: process three jars of {{ product }}
  plan:
  - module: jar_cell
    task: process one jar of '{{ product }}'
  - module: jar_cell
    task: process one jar of '{{ product }}'
  - module: jar_cell
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_2\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_cell, conveyor: main_track, at: 0.05,\
    \ object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_cell,\
    \ conveyor: main_track, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival\
    \ + 2 * gap }}, module: jar_cell, conveyor: main_track, at: 0.05, object: {id: jar3, kind: jar, description: '{{ product\
    \ }} jar'}}\n"
- name: one_jar_one_bad
  weight: 0.5
  order: process one jar of {{ product }}
  plan:
  - module: jar_cell
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_2\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_cell, conveyor: main_track, at: 0.05,\
    \ object: {id: jar1, kind: jar, description: '{{ product }} jar', data: {reject: [level_check]}}}\n"
  situation: check_failed
- name: two_jars_one_bad
  weight: 0.5
  order: process two jars of {{ product }}
  plan:
  - module: jar_cell
    task: process one jar of '{{ product }}'
  - module: jar_cell
    task: process one jar of '{{ product }}'
  scenario: "plant: gen_line_2\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_cell, conveyor: main_track, at: 0.05,\
    \ object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_cell,\
    \ conveyor: main_track, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar', data: {reject: [level_check]}}}\n"
  situation: check_failed
fault_rate: 0.5
unexpected_ratio: 0.3
faults:
- fault: electrical
  module: jar_cell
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
  module: jar_cell
  component: outfeed_track
  on_call:
    function: run_outfeed_track
    n: 1
fault_variables:
  holder_stuck_target:
  - module: jar_cell
    component: K24
    on_call:
      function: drop_K24
      n: 1
  - module: jar_cell
    component: K26
    on_call:
      function: drop_K26
      n: 1
  - module: jar_cell
    component: K29
    on_call:
      function: drop_K29
      n: 1
  - module: jar_cell
    component: K35
    on_call:
      function: drop_K35
      n: 1
  - module: jar_cell
    component: K40
    on_call:
      function: drop_K40
      n: 1
  sensor_dead_target:
  - module: jar_cell
    component: SN12
  - module: jar_cell
    component: SN13
  - module: jar_cell
    component: SN14
  - module: jar_cell
    component: SN15
  - module: jar_cell
    component: SN16
  - module: jar_cell
    component: SN17
  machine_fail_target:
  - module: jar_cell
    component: M28
    t: 0
  - module: jar_cell
    component: M32
    t: 0
  - module: jar_cell
    component: M38
    t: 0
