plant: gen_divert_102
description: Two jars arrive 20 s apart; the second one fails the check.
seed: 0
order: check two jars of forest honey
arrivals:
- t: 0
  module: jar_line
  conveyor: main_track
  at: 0.05
  object:
    id: jar1
    kind: jar
    description: forest honey jar
- t: 20
  module: jar_line
  conveyor: main_track
  at: 0.05
  object:
    id: jar2
    kind: jar
    description: forest honey jar
    data:
      reject:
      - level_check
