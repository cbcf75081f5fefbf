# Generator spec of plant 'bottling_v1005', derived from the plant (shopfloor dataset derive-spec).
# Edit it and pass it with `shopfloor dataset generate --spec`. Recipes are Jinja templates
# of a scenario, its order and plan; variables are drawn per scenario, faults injected in a
# fault_rate share of them.
plant: bottling_v1005
variables:
  bottling_default_times:
  - [0.0, 12.0]
  - [0.0, 1.7]
  - [0.0, 5.5]
  - [0.0, 5.9]
  - [0.0, 9.2]
  - [0.0, 11.2]
  - [0.0, 7.8]
  - [0.0, 6.7]
  bottling_default_arrivals_0:
  - {id: bottle1, kind: bottle, description: 500 ml PET bottle, colour: green}
  - kind: bottle
    description: 500 ml PET bottle
    colour: green
    data:
      defect: cracked neck
      reject: [vision_check]
    id: bottle1
  - kind: bottle
    description: 500 ml PET bottle
    colour: green
    id: bottle1
    data:
      reject: [vision_check]
  bottling_default_arrivals_1:
  - id: bottle2
    kind: bottle
    description: 500 ml PET bottle
    colour: green
    data:
      defect: cracked neck
      reject: [vision_check]
  - {kind: bottle, description: 500 ml PET bottle, colour: green, id: bottle2}
  - kind: bottle
    description: 500 ml PET bottle
    colour: green
    id: bottle2
    data:
      reject: [vision_check]
recipes:
- name: bottling_default
  order: bottle two units of apple juice and palletize those that pass the check
  plan:
  - {module: bottling_cell, task: 'fill, cap and check one bottle of ''apple juice'''}
  - {module: palletizing_cell, task: palletize the bottle if it passes the check}
  - {module: bottling_cell, task: 'fill, cap and check one bottle of ''apple juice'''}
  - {module: palletizing_cell, task: palletize the bottle if it passes the check}
  scenario: |
    plant: bottling_v1005
    arrivals:
    - t: {{ bottling_default_times[0] }}
      module: bottling_cell
      conveyor: infeed
      at: 0.05
      object: {{ bottling_default_arrivals_0 | tojson }}
    - t: {{ bottling_default_times[1] }}
      module: bottling_cell
      conveyor: infeed
      at: 0.05
      object: {{ bottling_default_arrivals_1 | tojson }}
fault_rate: 0.6
unexpected_ratio: 0.3
faults:
- {fault: conveyor_stuck, module: bottling_cell, component: infeed, t: 0}
- {fault: conveyor_stuck, module: bottling_cell, component: belt_b, t: 0}
- fault: holder_stuck
  module: bottling_cell
  component: stop_12
  on_call: {function: lift_entry_stop, n: '{{ call_n }}'}
- fault: holder_stuck
  module: bottling_cell
  component: stop_11
  on_call: {function: lift_dose_stop, n: '{{ call_n }}'}
- fault: holder_stuck
  module: bottling_cell
  component: cap_stop
  on_call: {function: lift_cap_stop, n: '{{ call_n }}'}
- {fault: sensor_dead, module: bottling_cell, component: PX1, t: 0}
- {fault: sensor_chatter, module: bottling_cell, component: PX1, t: 0}
- {fault: sensor_dead, module: bottling_cell, component: B106, t: 0}
- {fault: sensor_chatter, module: bottling_cell, component: B106, t: 0}
- {fault: sensor_dead, module: bottling_cell, component: B102, t: 0}
- {fault: sensor_chatter, module: bottling_cell, component: B102, t: 0}
- {fault: sensor_dead, module: bottling_cell, component: PX5, t: 0}
- {fault: sensor_chatter, module: bottling_cell, component: PX5, t: 0}
- fault: machine_fail
  module: bottling_cell
  component: filler
  on_call: {function: dose_bottle, n: '{{ call_n }}'}
- fault: machine_fail
  module: bottling_cell
  component: capper
  on_call: {function: screw_cap, n: '{{ call_n }}'}
- fault: machine_fail
  module: bottling_cell
  component: camera
  on_call: {function: verify_bottle, n: '{{ call_n }}'}
- fault: switch_stuck
  module: bottling_cell
  component: W21
  on_call: {function: switch_reject_flap, n: '{{ call_n }}'}
- {fault: electrical, module: bottling_cell, t: '{{ power_at }}'}
- {fault: conveyor_stuck, module: palletizing_cell, component: pick_belt, t: 0}
- {fault: holder_stuck, module: palletizing_cell, component: stop_13, t: 0}
- {fault: sensor_dead, module: palletizing_cell, component: B103, t: 0}
- {fault: sensor_chatter, module: palletizing_cell, component: B103, t: 0}
- fault: arm_pick_fail
  module: palletizing_cell
  component: palletizer
  on_call: {function: pick_bottle, n: 1}
- {fault: electrical, module: palletizing_cell, t: '{{ power_at }}'}
fault_variables:
  call_n: [1, 1, 2]
  power_at: [5.0, 15.0, 30.0, 60.0]
