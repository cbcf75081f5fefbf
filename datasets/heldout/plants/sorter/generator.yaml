# Generator spec of plant 'sorter', derived from the plant (shopfloor dataset derive-spec).
# Edit it and pass it with `shopfloor dataset generate --spec`. Recipes are Jinja templates
# of a scenario, its order and plan; variables are drawn per scenario, faults injected in a
# fault_rate share of them.
plant: sorter
variables:
  default_times:
  - [2.0, 22.0, 42.0]
  - [0.0, 11.7, 32.2]
  - [0.0, 10.6, 32.1]
  - [0.0, 10.3, 32.3]
  - [0.0, 17.7, 38.1]
  - [0.0, 15.4, 34.9]
  - [0.0, 17.8, 37.3]
  - [0.0, 16.7, 35.7]
  default_arrivals_0:
  - {id: parcel1, description: small cardboard parcel, shape: box, colour: brown, rfid: 'parcel 1001, destination: Hamburg,
      condition: ok'}
  - {description: small cardboard parcel, shape: box, colour: brown, rfid: 'parcel 1002, destination: Munich, condition: damaged',
    id: parcel1}
  - {description: small cardboard parcel, shape: box, colour: brown, rfid: 'parcel 1003, destination: Berlin, condition: ok',
    id: parcel1}
  default_arrivals_1:
  - {id: parcel2, description: small cardboard parcel, shape: box, colour: brown, rfid: 'parcel 1002, destination: Munich,
      condition: damaged'}
  - {description: small cardboard parcel, shape: box, colour: brown, rfid: 'parcel 1001, destination: Hamburg, condition:
      ok', id: parcel2}
  - {description: small cardboard parcel, shape: box, colour: brown, rfid: 'parcel 1003, destination: Berlin, condition: ok',
    id: parcel2}
  default_arrivals_2:
  - {id: parcel3, description: small cardboard parcel, shape: box, colour: brown, rfid: 'parcel 1003, destination: Berlin,
      condition: ok'}
  - {description: small cardboard parcel, shape: box, colour: brown, rfid: 'parcel 1001, destination: Hamburg, condition:
      ok', id: parcel3}
  - {description: small cardboard parcel, shape: box, colour: brown, rfid: 'parcel 1002, destination: Munich, condition: damaged',
    id: parcel3}
recipes:
- name: default
  order: sort the incoming parcels, rejecting those whose tag says 'damaged'
  plan:
  - {module: sorting_cell, task: 'sort one parcel, sending it to the reject bin if its tag says ''damaged'''}
  - {module: sorting_cell, task: 'sort one parcel, sending it to the reject bin if its tag says ''damaged'''}
  - {module: sorting_cell, task: 'sort one parcel, sending it to the reject bin if its tag says ''damaged'''}
  scenario: |
    plant: sorter
    arrivals:
    - t: {{ default_times[0] }}
      module: sorting_cell
      conveyor: infeed_belt
      at: PE1
      object: {{ default_arrivals_0 | tojson }}
    - t: {{ default_times[1] }}
      module: sorting_cell
      conveyor: infeed_belt
      at: PE1
      object: {{ default_arrivals_1 | tojson }}
    - t: {{ default_times[2] }}
      module: sorting_cell
      conveyor: infeed_belt
      at: PE1
      object: {{ default_arrivals_2 | tojson }}
fault_rate: 0.6
unexpected_ratio: 0.3
faults:
- fault: conveyor_stuck
  module: sorting_cell
  component: infeed_belt
  on_call: {function: run_belts, n: '{{ call_n }}'}
- {fault: conveyor_stuck, module: sorting_cell, component: accept_belt, t: 0}
- {fault: conveyor_stuck, module: sorting_cell, component: reject_chute, t: 0}
- {fault: sensor_dead, module: sorting_cell, component: PE1, t: 0}
- {fault: sensor_chatter, module: sorting_cell, component: PE1, t: 0}
- {fault: sensor_dead, module: sorting_cell, component: PE2, t: 0}
- {fault: sensor_chatter, module: sorting_cell, component: PE2, t: 0}
- fault: holder_stuck
  module: sorting_cell
  component: gate
  on_call: {function: open_gate, n: '{{ call_n }}'}
- {fault: sensor_dead, module: sorting_cell, component: PE4, t: 0}
- {fault: sensor_chatter, module: sorting_cell, component: PE4, t: 0}
- {fault: sensor_dead, module: sorting_cell, component: PE3, t: 0}
- {fault: sensor_chatter, module: sorting_cell, component: PE3, t: 0}
- fault: rfid_fail
  module: sorting_cell
  component: tag_reader
  on_call: {function: read_tag, n: '{{ call_n }}'}
- fault: switch_stuck
  module: sorting_cell
  component: diverter
  on_call: {function: set_diverter, n: '{{ call_n }}'}
fault_variables:
  call_n: [1, 1, 2]
