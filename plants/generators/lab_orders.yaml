# Orders and their plans for the lab plant's manager (MES): the data the manager is trained
# and scored on (`shopfloor dataset plans --plant plants/lab.yaml --spec plants/generators/lab_orders.yaml`).
#
# Each recipe is one kind of order the plant can carry out, with several phrasings (Jinja
# templates) and the plan that serves it. `test_orders` are phrasings that only ever reach
# the test split, so the test measures orders worded in a way training never showed.
# Every rendered plan is checked against the plant when the data is made: module ids,
# capability wording (the plan grammar's), and that the MES's own routing leaves it as it is.
#
# What this plant can do (its conveyor links, plants/lab.yaml): the Storage Station feeds
# the Inspection Station; the Painting Station's outlet feeds the CNC Station; a workpiece
# leaves the line only by the robot from the Inspection or CNC Station. So a painted
# workpiece is always machined after painting, whatever order the user names the steps in,
# and the CNC parameters are the capability's (the order cannot change them).
plant: lab
kind: orders
variables:
  colour: [white, red, black, blue, grey, green, yellow, silver, brown, pink]
  material:
    - {word: plastic, Material: Plastic}
    - {word: metal, Material: Metal}
    - {word: aluminium, Material: Aluminium}
    - {word: wooden, Material: Wood}
    - {word: wood, Material: Wood}
  shape: [cylinder, cube, disc, block, prism]
  machining:
    - {processing: Drilling, verb: drill, ed: drilled, ing: drilling}
    - {processing: Milling, verb: mill, ed: milled, ing: milling}
  paint_colour: [red, blue, green, yellow, white, black]
  paint:
    - {mode: triangle, text: with a triangle}
    - {mode: triangle, text: with triangles}
    - {mode: triangle, text: with a triangle pattern}
    - {mode: stripe, text: with stripes}
    - {mode: stripe, text: with a stripe}
    - {mode: stripe, text: in stripes}
    - {mode: dot, text: with dots}
    - {mode: dot, text: with a dot pattern}
    - {mode: dot, text: dotted}
    - {mode: full, text: fully}
    - {mode: full, text: all over}
    - {mode: full, text: in full}
# Shorthands every template may use.
aliases:
  wp: "{{ colour }} {{ material.word }} {{ shape }}"
validation_share: 0.1

recipes:
  - name: full_order
    weight: 3
    reason: retrieve, inspect, paint, then machine (the line order) and deliver to the user
    orders:
      - take a {{ wp }} out of storage, inspect it, {{ machining.verb }} it, paint it {{ paint_colour }} {{ paint.text }} and bring it to me
      - I need a {{ wp }} from storage; inspect it, {{ machining.verb }} it, paint it {{ paint_colour }} {{ paint.text }}, then bring it to me
      - get a {{ wp }} from the storage, have it inspected, {{ machining.ed }} and painted {{ paint_colour }} {{ paint.text }}, and deliver it to me
      - retrieve a {{ wp }}, inspect it, paint it {{ paint_colour }} {{ paint.text }}, {{ machining.verb }} it and bring it to me
      - please fetch a {{ wp }} from storage, check it at inspection, {{ machining.verb }} it, paint it {{ paint_colour }} {{ paint.text }} and hand it over to me
      - a {{ wp }} from storage, inspected, {{ machining.ed }}, painted {{ paint_colour }} {{ paint.text }}, delivered to me
      - take a {{ wp }} out of storage and inspect it; then {{ machining.verb }} it and paint it {{ paint_colour }} {{ paint.text }}; bring it to me
    test_orders:
      - could you take a {{ wp }} from storage, inspect it, {{ machining.verb }} it and paint it {{ paint_colour }} {{ paint.text }}? then bring it to me
      - I'd like a {{ wp }} out of storage, inspected, painted {{ paint_colour }} {{ paint.text }} and {{ machining.ed }}, and delivered to me
    plan:
      - {module: storage_station, task: "retrieve a '{{ wp }}' from the storage station"}
      - {module: inspection_station, task: "inspect the workpiece and load the workpiece on transport robot"}
      - {module: robot, task: "load the workpiece from Inspection Station and transport it to Painting Station"}
      - {module: painting_station, task: "paint the workpiece with the parameter {'color': '{{ paint_colour }}', 'mode': '{{ paint.mode }}'}"}
      - {module: cnc_station, task: "process the workpiece with the parameter {'material': '{{ material.Material }}', 'processing': '{{ machining.processing }}', 'spindle_rpm': 1200, 'cutting_depth': 1.0, 'cutting_length': 12}"}
      - {module: robot, task: "load the workpiece from CNC Station and transport it to user"}

  - name: machining_order
    weight: 1.5
    reason: retrieve, inspect, machine and deliver to the user
    orders:
      - take a {{ wp }} out of storage, inspect it, {{ machining.verb }} it and bring it to me
      - I need a {{ wp }} from storage, inspected and {{ machining.ed }}, delivered to me
      - get a {{ wp }} from storage, have it inspected, {{ machining.verb }} it, no painting, and bring it to me
      - retrieve a {{ wp }}, inspect it, then {{ machining.verb }} it and hand it over to me
      - please fetch a {{ wp }} from storage for inspection and {{ machining.ing }}, then bring it to me
    test_orders:
      - could you {{ machining.verb }} a {{ wp }} from storage after inspecting it and bring it to me?
    plan:
      - {module: storage_station, task: "retrieve a '{{ wp }}' from the storage station"}
      - {module: inspection_station, task: "inspect the workpiece and load the workpiece on transport robot"}
      - {module: robot, task: "load the workpiece from Inspection Station and transport it to CNC Station"}
      - {module: cnc_station, task: "process the workpiece with the parameter {'material': '{{ material.Material }}', 'processing': '{{ machining.processing }}', 'spindle_rpm': 1200, 'cutting_depth': 1.0, 'cutting_length': 12}"}
      - {module: robot, task: "load the workpiece from CNC Station and transport it to user"}

  - name: inspection_order
    weight: 1
    reason: retrieve, inspect and deliver to the user
    orders:
      - take a {{ wp }} out of storage, inspect it and bring it to me
      - I need a {{ wp }} from storage, inspected, delivered to me
      - get a {{ wp }} out of storage and have it inspected before bringing it to me
      - retrieve a {{ wp }}, inspect it and hand it over to me
      - please fetch a {{ wp }} from storage, check it at inspection and bring it to me
    test_orders:
      - could you check a {{ wp }} from storage at inspection and then bring it to me?
    plan:
      - {module: storage_station, task: "retrieve a '{{ wp }}' from the storage station"}
      - {module: inspection_station, task: "inspect the workpiece and load the workpiece on transport robot"}
      - {module: robot, task: "load the workpiece from Inspection Station and transport it to user"}

  - name: import
    weight: 1
    reason: store the workpiece in the storage station
    orders:
      - put the {{ wp }} into storage
      - store the {{ wp }}
      - import a {{ wp }} into the storage station
      - the {{ wp }} on the carrier goes into storage
      - please put a {{ wp }} on a free shelf of the storage
    test_orders:
      - please put this {{ wp }} away in storage
    plan:
      - {module: storage_station, task: "import a '{{ wp }}' into the storage station"}
