plant: gen_line_2
description: Two jars arrive 47 s apart.
seed: 0
order: process two jars of grain mustard
arrivals:
- t: 0
  module: jar_cell
  conveyor: main_track
  at: 0.05
  object:
    id: jar1
    kind: jar
    description: grain mustard jar
- t: 47
  module: jar_cell
  conveyor: main_track
  at: 0.05
  object:
    id: jar2
    kind: jar
    description: grain mustard jar
