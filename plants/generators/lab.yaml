# Randomised scenarios of the lab plant for the dataset generator
# (`shopfloor dataset generate --plant plants/lab.yaml --spec plants/generators/lab.yaml`).
# Each recipe is a Jinja template of a scenario file plus the plan of its order; the
# generator draws the variables, renders them, and injects one fault (from `faults`) in a
# `fault_rate` share of the scenarios. Fault entries are templates too. Each scenario's
# `expect:` is the end state `shopfloor bench` judges an episode by (read from the twin).
plant: lab
variables:
  workpiece:
    - {description: white plastic cylinder, colour: white, material: plastic, Material: Plastic, shape: cylinder}
    - {description: red plastic cylinder, colour: red, material: plastic, Material: Plastic, shape: cylinder}
    - {description: black metal cube, colour: black, material: metal, Material: Metal, shape: cube}
    - {description: blue plastic cube, colour: blue, material: plastic, Material: Plastic, shape: cube}
    - {description: grey aluminium cylinder, colour: grey, material: aluminium, Material: Aluminium, shape: cylinder}
    - {description: green wooden cube, colour: green, material: wood, Material: Wood, shape: cube}
    - {description: yellow plastic cylinder, colour: yellow, material: plastic, Material: Plastic, shape: cylinder}
  other:
    - {description: silver metal cylinder, colour: grey, material: metal, shape: cylinder}
    - {description: white wooden cube, colour: white, material: wood, shape: cube}
  shelf: [A_11, A_12, A_13, A_14, A_15, B_11, B_12, B_13, B_14, B_15, C_11, C_12, C_13, C_14, C_15]
  other_shelf: [A_11, B_12, C_15]
  paint_color: [red, blue, green, yellow, white, black]
  paint_mode: [full, triangle, stripe, dot]
  processing: [Drilling, Milling]
  rpm: [800, 1000, 1200, 1500, 2000]
  depth: [0.5, 1.0, 1.5, 2.0]
  length: [8, 10, 12, 15, 20]
  arrival: [5, 10, 23, 30]

recipes:
  - name: full_order
    weight: 3
    order: >-
      take a {{ workpiece.description }} out of storage, inspect it, {{ 'drill' if processing == 'Drilling' else 'mill' }} it,
      paint it {{ paint_color }} with {{ paint_mode }} and bring it to me
    plan:
      - {module: storage_station, task: "retrieve a '{{ workpiece.description }}' from the storage station"}
      - {module: inspection_station, task: "inspect the workpiece and load the workpiece on transport robot"}
      - {module: robot, task: "load the workpiece from Inspection Station and transport it to Painting Station"}
      - {module: painting_station, task: "paint the workpiece with the parameter {'color': '{{ paint_color }}', 'mode': '{{ paint_mode }}'}"}
      - {module: cnc_station, task: "process the workpiece with the parameter {'material': '{{ workpiece.Material }}', 'processing': '{{ processing }}', 'spindle_rpm': {{ rpm }}, 'cutting_depth': {{ depth }}, 'cutting_length': {{ length }}}"}
      - {module: robot, task: "load the workpiece from CNC Station and transport it to user"}
    scenario: |
      plant: lab
      inventory:
        - module: storage_station
          position: {{ shelf }}
          workpiece: {description: {{ workpiece.description }}, colour: {{ workpiece.colour }}, material: {{ workpiece.material }}, shape: {{ workpiece.shape }}}
        {% if other_shelf != shelf %}
        - module: storage_station
          position: {{ other_shelf }}
          workpiece: {description: {{ other.description }}, colour: {{ other.colour }}, material: {{ other.material }}, shape: {{ other.shape }}}
        {% endif %}
      arrivals:
        - {t: {{ arrival }}, module: storage_station, conveyor: C1, at: BG56, object: {kind: carrier}}
      expect:
        objects:
          - description: {{ workpiece.description }}
            at: user
            processes: [inspection, painting, {process: cnc, tool: {{ 'drill' if processing == 'Drilling' else 'mill' }}, spindle_rpm: {{ rpm }}, cutting_depth: {{ depth }}, cutting_length: {{ length }}}]
            results: {paint: {color: {{ paint_color }}, mode: {{ paint_mode }}}, {{ 'drilled' if processing == 'Drilling' else 'milled' }}: true}
        {% if other_shelf != shelf %}
          - {description: {{ other.description }}, at: {{ other_shelf }}, processes: []}
        {% endif %}

  - name: retrieval_missing
    weight: 0.4
    situation: workpiece_missing
    order: take a {{ workpiece.description }} out of storage and bring it to me
    plan:
      - {module: storage_station, task: "retrieve a '{{ workpiece.description }}' from the storage station"}
    scenario: |
      plant: lab
      inventory:
        - module: storage_station
          position: {{ other_shelf }}
          workpiece: {description: {{ other.description }}, colour: {{ other.colour }}, material: {{ other.material }}, shape: {{ other.shape }}}
      arrivals:
        - {t: {{ arrival }}, module: storage_station, conveyor: C1, at: BG56, object: {kind: carrier}}
      expect:
        alert: true
        objects:
          - {description: {{ other.description }}, at: {{ other_shelf }}, processes: []}

  - name: import
    weight: 1
    order: put the {{ workpiece.description }} into storage
    plan:
      - {module: storage_station, task: "import a '{{ workpiece.description }}' into the storage station"}
    scenario: |
      plant: lab
      inventory:
        - module: storage_station
          position: {{ other_shelf }}
          workpiece: {description: {{ other.description }}, colour: {{ other.colour }}, material: {{ other.material }}, shape: {{ other.shape }}}
      arrivals:
        - {t: {{ arrival }}, module: storage_station, conveyor: C1, at: BG56,
           object: {kind: carrier, carrying: {description: {{ workpiece.description }}, colour: {{ workpiece.colour }}, material: {{ workpiece.material }}, shape: {{ workpiece.shape }}}}}
      expect:
        objects:
          - {description: {{ workpiece.description }}, at: storage_station, processes: []}
          - {description: {{ other.description }}, at: {{ other_shelf }}, processes: []}

fault_rate: 0.85
unexpected_ratio: 0.3
faults:
  - {fault: conveyor_stuck, module: "{{ station }}", component: "{{ conveyor }}", on_call: {function: "conveyor_{{ conveyor[1] }}_run", n: 1}}
  - {fault: holder_stuck, module: "{{ station }}", component: "{{ holder }}", on_call: {function: "release_holder_{{ holder }}", n: 1}}
  - {fault: switch_stuck, module: "{{ handover_station }}", component: S1, on_call: {function: switch_actuate, n: 1}}
  - {fault: sensor_dead, module: "{{ station }}", component: "{{ sensor }}"}
  - {fault: sensor_chatter, module: "{{ station }}", component: "{{ sensor }}", t: 0}
  - {fault: rfid_fail, module: "{{ rfid_station }}", component: TF81, t: 0}
  - {fault: arm_pick_fail, module: storage_station, component: arm, t: 0}
  - {fault: machine_fail, module: "{{ machine.station }}", component: "{{ machine.id }}", t: 0}
  - {fault: communication, module: "{{ handover_station }}", t: 0}
  - {fault: electrical, module: "{{ station }}", t: "{{ 40 + arrival }}"}
  - {fault: robot_load_fail, module: robot, component: robotino, t: 0}
fault_variables:
  station: [storage_station, inspection_station, cnc_station, painting_station]
  conveyor: [C1, C2]
  holder: [H1, H2]
  sensor: [BG51, BG21, BG57]
  handover_station: [inspection_station, cnc_station]
  rfid_station: [storage_station, inspection_station]
  machine: [{station: cnc_station, id: cnc}, {station: painting_station, id: painter}]
