plant: gen_divert_101
description: Two jars arrive 21 s apart; the second one fails the check.
seed: 0
order: check two jars of tomato sauce
arrivals:
- t: 0
  module: jar_lane
  conveyor: main_conveyor
  at: 0.05
  object:
    id: jar1
    kind: jar
    description: tomato sauce jar
    rfid: 'jar 1001: tomato sauce'
- t: 21
  module: jar_lane
  conveyor: main_conveyor
  at: 0.05
  object:
    id: jar2
    kind: jar
    description: tomato sauce jar
    data:
      reject:
      - seal_check
    rfid: 'jar 1002: tomato sauce'
