# The reference episode with a fault: holder H2 of the Storage Station is stuck closed
# when the operator first releases it (expected reaction: alert the supervisor).
plant: lab
description: Retrieval from storage; H2 of the Storage Station does not open.
seed: 0
order: "take a white plastic cylinder out of storage, inspect it, drill it, paint it red with a triangle and bring it to me"
inventory:
  - module: storage_station
    position: A_13
    workpiece: {id: wp_white_cylinder, description: white plastic cylinder, colour: white, material: plastic, shape: cylinder}
arrivals:
  - {t: 23, module: storage_station, conveyor: C1, at: BG56, object: {id: carrier1, kind: carrier}}
faults:
  - fault: holder_stuck
    module: storage_station
    component: H2
    on_call: {function: release_holder_H2, n: 1}
# The right end: the Storage Station alerts that H2 does not open; the cylinder is not
# processed and never leaves the station.
expect:
  objects:
    - {id: wp_white_cylinder, processes: []}
# The order's reference plan (the manager's model plans by itself; the SOP program and
# `shopfloor bench --planner recipe` use this one).
plan:
  - {module: storage_station, task: "retrieve a 'white plastic cylinder' from the storage station"}
  - {module: inspection_station, task: "inspect the workpiece and load the workpiece on transport robot"}
  - {module: robot, task: "load the workpiece from Inspection Station and transport it to Painting Station"}
  - {module: painting_station, task: "paint the workpiece with the parameter {'color': 'red', 'mode': 'triangle'}"}
  - {module: cnc_station, task: "process the workpiece with the parameter {'material': 'Plastic', 'processing': 'Drilling', 'spindle_rpm': 1200, 'cutting_depth': 1.0, 'cutting_length': 12}"}
  - {module: robot, task: "load the workpiece from CNC Station and transport it to user"}
