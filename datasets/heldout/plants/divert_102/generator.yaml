plant: gen_divert_102
variables:
  product:
  - forest honey
  - pickled beets
  - plum jam
  - tomato sauce
  gap:
  - 20
  - 22
  - 25
  - 30
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 5
  - 10
  - 15
recipes:
- name: one_jar
  weight: 1.0
  order: check one jar of {{ product }}
  plan:
  - module: jar_line
    task: check one jar of '{{ product }}' and send it on if it passes the level check
  scenario: "plant: gen_divert_102\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: main_track, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n"
- name: two_jars
  weight: 2.0
  order: check two jars of {{ product }}
  plan:
  - module: jar_line
    task: check one jar of '{{ product }}' and send it on if it passes the level check
  - module: jar_line
    task: check one jar of '{{ product }}' and send it on if it passes the level check
  scenario: "plant: gen_divert_102\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: main_track, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_line,\
    \ conveyor: main_track, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n"
- name: three_jars
  weight: 1.0
  order: check three jars of {{ product }}
  plan:
  - module: jar_line
    task: check one jar of '{{ product }}' and send it on if it passes the level check
  - module: jar_line
    task: check one jar of '{{ product }}' and send it on if it passes the level check
  - module: jar_line
    task: check one jar of '{{ product }}' and send it on if it passes the level check
  scenario: "plant: gen_divert_102\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: main_track, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_line,\
    \ conveyor: main_track, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival\
    \ + 2 * gap }}, module: jar_line, conveyor: main_track, at: 0.05, object: {id: jar3, kind: jar, description: '{{ product\
    \ }} jar'}}\n"
- name: one_jar_one_bad
  weight: 1.5
  order: check one jar of {{ product }}
  plan:
  - module: jar_line
    task: check one jar of '{{ product }}' and send it on if it passes the level check
  scenario: "plant: gen_divert_102\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: main_track, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar', data: {reject: [level_check]}}}\n"
- name: two_jars_one_bad
  weight: 1.5
  order: check two jars of {{ product }}
  plan:
  - module: jar_line
    task: check one jar of '{{ product }}' and send it on if it passes the level check
  - module: jar_line
    task: check one jar of '{{ product }}' and send it on if it passes the level check
  scenario: "plant: gen_divert_102\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_line, conveyor: main_track, at:\
    \ 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar'}}\n  - {t: {{ arrival + 1 * gap }}, module: jar_line,\
    \ conveyor: main_track, at: 0.05, object: {id: jar2, kind: jar, description: '{{ product }} jar', data: {reject: [level_check]}}}\n"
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
- fault: conveyor_stuck
  module: jar_line
  component: reject_track
  on_call:
    function: run_reject_track
    n: 1
- fault: switch_stuck
  module: jar_line
  component: sweeper
  on_call:
    function: route_jar
    n: 1
fault_variables:
  holder_stuck_target:
  - module: jar_line
    component: buffer_stop
    on_call:
      function: release_buffer_stop
      n: 1
  - module: jar_line
    component: level_check_stop
    on_call:
      function: release_level_check_stop
      n: 1
  sensor_dead_target:
  - module: jar_line
    component: EY27
  - module: jar_line
    component: EY28
  - module: jar_line
    component: EY29
  - module: jar_line
    component: EY30
