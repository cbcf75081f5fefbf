plant: gen_line_4_v2504
description: Two jars arrive 38 s apart.
seed: 0
order: process two jars of plum jam
arrivals:
- t: 0
  module: jar_unit
  conveyor: main_conveyor
  at: 0.05
  object:
    id: jar1
    kind: jar
    description: plum jam jar
- t: 38
  module: jar_unit
  conveyor: main_conveyor
  at: 0.05
  object:
    id: jar2
    kind: jar
    description: plum jam jar
