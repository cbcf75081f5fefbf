# Generator spec of plant 'bottling_v3', derived from the plant (shopfloor dataset derive-spec).
# Edit it and pass it with `shopfloor dataset generate --spec`. Recipes are Jinja templates
# of a scenario, its order and plan; variables are drawn per scenario, faults injected in a
# fault_rate share of them.
plant: bottling_v3
variables:
  bottling_cell_fill_times:
  - [0.0]
  bottling_cell_fill_job:
  - order: fill, cap and check one bottle of '500 ml PET bottle'
    tasks: ['fill, cap and check one bottle of ''500 ml PET bottle''']
    object: {kind: bottle, description: 500 ml PET bottle, colour: green}
  bottling_cell_fill_check_failed_job:
  - order: fill, cap and check one bottle of '500 ml PET bottle'
    tasks: ['fill, cap and check one bottle of ''500 ml PET bottle''']
    object:
      kind: bottle
      description: 500 ml PET bottle
      colour: green
      data:
        reject: [vision_check]
recipes:
- name: bottling_cell_fill
  order: '{{ bottling_cell_fill_job.order }}'
  plan:
  - {module: bottling_cell, task: '{{ bottling_cell_fill_job.tasks[0] }}'}
  scenario: |
    plant: bottling_v3
    arrivals:
    - t: {{ bottling_cell_fill_times[0] }}
      module: bottling_cell
      conveyor: infeed
      at: 0.05
      object: {{ bottling_cell_fill_job.object | tojson }}
- name: bottling_cell_fill_check_failed
  weight: 0.4
  order: '{{ bottling_cell_fill_check_failed_job.order }}'
  plan:
  - {module: bottling_cell, task: '{{ bottling_cell_fill_check_failed_job.tasks[0] }}'}
  scenario: |
    plant: bottling_v3
    arrivals:
    - t: {{ bottling_cell_fill_times[0] }}
      module: bottling_cell
      conveyor: infeed
      at: 0.05
      object: {{ bottling_cell_fill_check_failed_job.object | tojson }}
fault_rate: 0.6
unexpected_ratio: 0.3
faults:
- {fault: conveyor_stuck, module: bottling_cell, component: infeed, t: 0}
- {fault: conveyor_stuck, module: bottling_cell, component: reject_lane, t: 0}
- fault: holder_stuck
  module: bottling_cell
  component: entry_stop
  on_call: {function: open_entry_stop, n: 1}
- fault: holder_stuck
  module: bottling_cell
  component: stop_22
  on_call: {function: open_dose_stop, n: 1}
- fault: holder_stuck
  module: bottling_cell
  component: stop_21
  on_call: {function: open_cap_stop, n: 1}
- {fault: sensor_dead, module: bottling_cell, component: PX12, t: 0}
- {fault: sensor_chatter, module: bottling_cell, component: PX12, t: 0}
- {fault: sensor_dead, module: bottling_cell, component: PX13, t: 0}
- {fault: sensor_chatter, module: bottling_cell, component: PX13, t: 0}
- {fault: sensor_dead, module: bottling_cell, component: PX14, t: 0}
- {fault: sensor_chatter, module: bottling_cell, component: PX14, t: 0}
- fault: machine_fail
  module: bottling_cell
  component: filler
  on_call: {function: dose_bottle, n: 1}
- fault: machine_fail
  module: bottling_cell
  component: capper
  on_call: {function: screw_cap, n: 1}
- fault: machine_fail
  module: bottling_cell
  component: camera
  on_call: {function: check_bottle, n: 1}
- fault: switch_stuck
  module: bottling_cell
  component: gate_a
  on_call: {function: switch_reject_flap, n: 1}
- {fault: electrical, module: bottling_cell, t: '{{ power_at }}'}
fault_variables:
  power_at: [5.0, 15.0, 30.0, 60.0]
