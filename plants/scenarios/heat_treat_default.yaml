# Two steel shafts roll into the hardening cell; the second one is too soft after
# quenching (the hardness test finds it): it must end in the scrap chute, the first one,
# heated to the order's temperature and engraved with its batch code, in the rack.
plant: heat_treat
description: Shaft 1 arrives at once, shaft 2 forty seconds later; the hardness test fails shaft 2.
seed: 0
order: "harden two shafts at 850 degrees and mark the good ones with batch code 'B-3107'"
arrivals:
  - {t: 0, module: hardening_cell, conveyor: roller_track, at: 0.05,
     object: {id: shaft1, kind: shaft, description: 40 mm steel drive shaft, colour: grey}}
  - {t: 40, module: hardening_cell, conveyor: roller_track, at: 0.05,
     object: {id: shaft2, kind: shaft, description: 40 mm steel drive shaft, colour: grey,
              data: {defect: soft core, reject: [hardness_test]}}}
# What `shopfloor bench` judges, from the twin's state at the end: shaft 1 heated to 850,
# quenched, engraved 'B-3107' and in the rack; shaft 2 heated and quenched, in the scrap chute.
expect:
  objects:
    - {id: shaft1, at: rack, processes: [{process: heating, temperature_c: 850}, quenching, {process: marking, text: B-3107}]}
    - {id: shaft2, at: scrap_chute, processes: [heating, quenching]}
