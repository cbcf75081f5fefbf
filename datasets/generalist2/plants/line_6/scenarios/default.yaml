plant: gen_line_6
description: Two jars arrive 26 s apart.
seed: 0
order: process two jars of tomato sauce
arrivals:
- t: 0
  module: jar_line
  conveyor: B15
  at: 0.05
  object:
    id: jar1
    kind: jar
    description: tomato sauce jar
- t: 26
  module: jar_line
  conveyor: B15
  at: 0.05
  object:
    id: jar2
    kind: jar
    description: tomato sauce jar
