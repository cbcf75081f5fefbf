plant: lab_v4
description: The storage holds a white plastic cylinder at A_13; an empty carrier arrives at the Stock Workstation's infeed
  sensor PX21 to take it out.
seed: 0
order: take a white plastic cylinder out of storage, inspect it, drill it, paint it red with a triangle and bring it to me
inventory:
- module: storage_station
  position: A_13
  workpiece:
    id: wp_white_cylinder
    description: white plastic cylinder
    colour: white
    material: plastic
    shape: cylinder
    rfid: 'white plastic cylinder, material: Plastic, diameter 40 mm, height 40 mm'
- module: storage_station
  position: B_11
  workpiece:
    id: wp_red_cylinder
    description: red plastic cylinder
    colour: red
    material: plastic
    shape: cylinder
- module: storage_station
  position: C_14
  workpiece:
    id: wp_grey_cube
    description: grey aluminium cube
    colour: grey
    material: aluminium
    shape: cube
arrivals:
- t: 23
  module: storage_station
  conveyor: belt_d
  at: PX21
  object:
    id: carrier1
    kind: carrier
