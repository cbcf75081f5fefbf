# Two empty bottles reach the bottling cell's entry stop; the second one has a cracked neck
# that the vision check finds: it must end in the reject lane, the first one on the pallet.
plant: bottling
description: Bottle 1 arrives at once, bottle 2 twelve seconds later; the camera rejects bottle 2.
seed: 0
order: "bottle two units of apple juice and palletize those that pass the check"
arrivals:
  - {t: 0, module: bottling_cell, conveyor: infeed, at: 0.05,
     object: {id: bottle1, kind: bottle, description: 500 ml PET bottle, colour: green}}
  - {t: 12, module: bottling_cell, conveyor: infeed, at: 0.05,
     object: {id: bottle2, kind: bottle, description: 500 ml PET bottle, colour: green,
              data: {defect: cracked neck, reject: [vision_check]}}}
# What `shopfloor bench` judges, from the twin's state at the end: bottle 1 filled, capped and
# on the pallet; bottle 2 filled and capped, in the reject lane.
expect:
  objects:
    - {id: bottle1, at: pallet, processes: [{process: filling, volume_ml: 500}, {process: capping, torque_ncm: 120}]}
    - {id: bottle2, at: reject_lane, processes: [filling, capping]}
