plant: sorter
description: Parcels arrive every 20 s at PE1; the second one is tagged as damaged.
seed: 0
order: sort the incoming parcels, rejecting those whose tag says 'damaged'
arrivals:
- t: 2
  module: sorting_cell
  conveyor: infeed_belt
  at: PE1
  object:
    id: parcel1
    description: small cardboard parcel
    shape: box
    colour: brown
    rfid: 'parcel 1001, destination: Hamburg, condition: ok'
- t: 22
  module: sorting_cell
  conveyor: infeed_belt
  at: PE1
  object:
    id: parcel2
    description: small cardboard parcel
    shape: box
    colour: brown
    rfid: 'parcel 1002, destination: Munich, condition: damaged'
- t: 42
  module: sorting_cell
  conveyor: infeed_belt
  at: PE1
  object:
    id: parcel3
    description: small cardboard parcel
    shape: box
    colour: brown
    rfid: 'parcel 1003, destination: Berlin, condition: ok'
expect:
  objects:
  - id: parcel1
    at: accept_belt
    processes: []
  - id: parcel2
    at: reject_chute
    processes: []
  - id: parcel3
    at: accept_belt
    processes: []
