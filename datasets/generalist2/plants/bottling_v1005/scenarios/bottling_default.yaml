plant: bottling_v1005
description: Bottle 1 arrives at once, bottle 2 twelve seconds later; the camera rejects bottle 2.
seed: 0
order: bottle two units of apple juice and palletize those that pass the check
arrivals:
- t: 0
  module: bottling_cell
  conveyor: infeed
  at: 0.05
  object:
    id: bottle1
    kind: bottle
    description: 500 ml PET bottle
    colour: green
- t: 12
  module: bottling_cell
  conveyor: infeed
  at: 0.05
  object:
    id: bottle2
    kind: bottle
    description: 500 ml PET bottle
    colour: green
    data:
      defect: cracked neck
      reject:
      - vision_check
