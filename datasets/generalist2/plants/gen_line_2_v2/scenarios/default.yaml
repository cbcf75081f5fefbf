plant: gen_line_2_v2
description: Two jars arrive 47 s apart.
seed: 0
order: process two jars of grain mustard
arrivals:
- t: 0
  module: jar_cell
  conveyor: CV2
  at: 0.05
  object:
    id: jar1
    kind: jar
    description: grain mustard jar
- t: 47
  module: jar_cell
  conveyor: CV2
  at: 0.05
  object:
    id: jar2
    kind: jar
    description: grain mustard jar
