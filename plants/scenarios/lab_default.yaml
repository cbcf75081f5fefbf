# The reference episode of the lab plant: retrieve, inspect, drill, paint, deliver.
# Times are seconds after the plant's clock_start (12:04:00) or "HH:MM:SS".
plant: lab
description: >-
  The storage holds a white plastic cylinder at A_13; an empty carrier arrives at the
  Storage Station's infeed sensor BG56 to take it out.
seed: 0
order: "take a white plastic cylinder out of storage, inspect it, drill it, paint it red with a triangle and bring it to me"
inventory:
  - module: storage_station
    position: A_13
    workpiece:
      id: wp_white_cylinder
      description: white plastic cylinder
      colour: white
      material: plastic
      shape: cylinder
      rfid: "white plastic cylinder, material: Plastic, diameter 40 mm, height 40 mm"
  - module: storage_station
    position: B_11
    workpiece: {id: wp_red_cylinder, description: red plastic cylinder, colour: red, material: plastic, shape: cylinder}
  - module: storage_station
    position: C_14
    workpiece: {id: wp_grey_cube, description: grey aluminium cube, colour: grey, material: aluminium, shape: cube}
arrivals:
  - t: 23
    module: storage_station
    conveyor: C1
    at: BG56
    object: {id: carrier1, kind: carrier}
# What `shopfloor bench` judges, from the twin's state at the end: the cylinder with the user,
# inspected, drilled as ordered and painted red with a triangle, nothing else done to it; the
# other workpieces untouched in their places.
expect:
  objects:
    - id: wp_white_cylinder
      at: user
      processes: [inspection, painting, {process: cnc, tool: drill, spindle_rpm: 1200}]
      results: {paint: {color: red, mode: triangle}, drilled: true, inspected: true}
    - {id: wp_red_cylinder, at: B_11, processes: []}
    - {id: wp_grey_cube, at: C_14, processes: []}
# The order's reference plan (the manager's model plans by itself; the SOP program and
# `shopfloor bench --planner recipe` use this one).
plan:
  - {module: storage_station, task: "retrieve a 'white plastic cylinder' from the storage station"}
  - {module: inspection_station, task: "inspect the workpiece and load the workpiece on transport robot"}
  - {module: robot, task: "load the workpiece from Inspection Station and transport it to Painting Station"}
  - {module: painting_station, task: "paint the workpiece with the parameter {'color': 'red', 'mode': 'triangle'}"}
  - {module: cnc_station, task: "process the workpiece with the parameter {'material': 'Plastic', 'processing': 'Drilling', 'spindle_rpm': 1200, 'cutting_depth': 1.0, 'cutting_length': 12}"}
  - {module: robot, task: "load the workpiece from CNC Station and transport it to user"}
