plant: gen_line_1_v1
description: Two jars arrive 25 s apart.
seed: 0
order: process two jars of grain mustard
arrivals:
- t: 0
  module: jar_line
  conveyor: K102
  at: 0.05
  object:
    id: jar1
    kind: jar
    description: grain mustard jar
- t: 25
  module: jar_line
  conveyor: K102
  at: 0.05
  object:
    id: jar2
    kind: jar
    description: grain mustard jar
