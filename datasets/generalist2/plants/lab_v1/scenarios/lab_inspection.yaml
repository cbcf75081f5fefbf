plant: lab_v1
description: A white plastic cylinder arrives on a carrier at the Inspection Station's BG56.
seed: 0
order: inspect the white plastic cylinder and hand it to the robot
arrivals:
- t: 5
  module: inspection_station
  conveyor: belt_b
  at: BG56
  object:
    kind: carrier
    carrying:
      description: white plastic cylinder
      colour: white
      material: plastic
      shape: cylinder
      rfid: 'white plastic cylinder, material: Plastic, diameter 40 mm, height 40 mm'
