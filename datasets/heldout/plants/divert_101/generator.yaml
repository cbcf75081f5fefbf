plant: gen_divert_101
variables:
  product:
  - tomato sauce
  - apricot jam
  - plum jam
  - forest honey
  gap:
  - 19
  - 21
  - 24
  - 29
  arrival:
  - 0
  - 2
  - 5
  power_cut:
  - 4
  - 9
  - 14
recipes:
- name: one_jar
  weight: 1.0
  order: check one jar of {{ product }}
  plan:
  - module: jar_lane
    task: check one jar of '{{ product }}' and send it on if it passes the seal test
  scenario: "plant: gen_divert_101\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_lane, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar', rfid: \"jar {{ 1000 + 0 }}: {{ product }}\"\
    }}\n"
- name: two_jars
  weight: 2.0
  order: check two jars of {{ product }}
  plan:
  - module: jar_lane
    task: check one jar of '{{ product }}' and send it on if it passes the seal test
  - module: jar_lane
    task: check one jar of '{{ product }}' and send it on if it passes the seal test
  scenario: "plant: gen_divert_101\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_lane, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar', rfid: \"jar {{ 1000 + 0 }}: {{ product }}\"\
    }}\n  - {t: {{ arrival + 1 * gap }}, module: jar_lane, conveyor: main_conveyor, at: 0.05, object: {id: jar2, kind: jar,\
    \ description: '{{ product }} jar', rfid: \"jar {{ 1000 + 1 }}: {{ product }}\"}}\n"
- name: three_jars
  weight: 1.0
  order: check three jars of {{ product }}
  plan:
  - module: jar_lane
    task: check one jar of '{{ product }}' and send it on if it passes the seal test
  - module: jar_lane
    task: check one jar of '{{ product }}' and send it on if it passes the seal test
  - module: jar_lane
    task: check one jar of '{{ product }}' and send it on if it passes the seal test
  scenario: "plant: gen_divert_101\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_lane, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar', rfid: \"jar {{ 1000 + 0 }}: {{ product }}\"\
    }}\n  - {t: {{ arrival + 1 * gap }}, module: jar_lane, conveyor: main_conveyor, at: 0.05, object: {id: jar2, kind: jar,\
    \ description: '{{ product }} jar', rfid: \"jar {{ 1000 + 1 }}: {{ product }}\"}}\n  - {t: {{ arrival + 2 * gap }}, module:\
    \ jar_lane, conveyor: main_conveyor, at: 0.05, object: {id: jar3, kind: jar, description: '{{ product }} jar', rfid: \"\
    jar {{ 1000 + 2 }}: {{ product }}\"}}\n"
- name: one_jar_one_bad
  weight: 1.5
  order: check one jar of {{ product }}
  plan:
  - module: jar_lane
    task: check one jar of '{{ product }}' and send it on if it passes the seal test
  scenario: "plant: gen_divert_101\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_lane, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar', rfid: \"jar {{ 1000 + 0 }}: {{ product }}\"\
    , data: {reject: [seal_check]}}}\n"
- name: two_jars_one_bad
  weight: 1.5
  order: check two jars of {{ product }}
  plan:
  - module: jar_lane
    task: check one jar of '{{ product }}' and send it on if it passes the seal test
  - module: jar_lane
    task: check one jar of '{{ product }}' and send it on if it passes the seal test
  scenario: "plant: gen_divert_101\narrivals:\n  - {t: {{ arrival + 0 * gap }}, module: jar_lane, conveyor: main_conveyor,\
    \ at: 0.05, object: {id: jar1, kind: jar, description: '{{ product }} jar', rfid: \"jar {{ 1000 + 0 }}: {{ product }}\"\
    }}\n  - {t: {{ arrival + 1 * gap }}, module: jar_lane, conveyor: main_conveyor, at: 0.05, object: {id: jar2, kind: jar,\
    \ description: '{{ product }} jar', rfid: \"jar {{ 1000 + 1 }}: {{ product }}\", data: {reject: [seal_check]}}}\n"
fault_rate: 0.5
unexpected_ratio: 0.3
faults:
- fault: electrical
  module: jar_lane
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
- fault: rfid_fail
  module: jar_lane
  component: TR52
  t: 0
- fault: conveyor_stuck
  module: jar_lane
  component: reject_conveyor
  on_call:
    function: drive_reject_conveyor
    n: 1
- fault: switch_stuck
  module: jar_lane
  component: paddle
  on_call:
    function: route_jar
    n: 1
fault_variables:
  holder_stuck_target:
  - module: jar_lane
    component: Q49
    on_call:
      function: Q49_open
      n: 1
  - module: jar_lane
    component: Q50
    on_call:
      function: Q50_open
      n: 1
  sensor_dead_target:
  - module: jar_lane
    component: PS67
  - module: jar_lane
    component: PS68
  - module: jar_lane
    component: PS69
  - module: jar_lane
    component: PS70
