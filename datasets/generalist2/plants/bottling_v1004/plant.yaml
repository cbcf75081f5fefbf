# Plant variant bottling_v1004 (shopfloor plant mutate); edits in variant.json.
plant:
  name: bottling_v1004
  description: 'A bottling line: the filling station fills, caps and checks each bottle and sends bad ones through the reject
    gate; the loading station sets the good ones onto a pallet.'
  clock_start: 06:00:00
  prompts: ../../../../prompts
  manager_scope: Line Control
models:
  default: local/gemma3-270m
objects:
  bottle:
    id_prefix: bottle
fragments:
  cell_common:
    description: Job events, the shift lead, halt and stand-by shared by both cells.
    placement: after
    functions:
    - name: alert_to_supervisor
      description: Tell the shift lead about a problem that needs a person.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, in a few words.
      examples:
      - alert_to_supervisor('reject gate stuck')
      effect:
        type: alert
    - name: halt_cell
      description: Halt everything the cell is doing at once.
      effect:
        type: emergency_stop
    - name: no_action
      description: Nothing to do now (a bottle is still on its way, a machine is still working).
      effect:
        type: no_action
    events:
    - id: job_in_line
      trigger:
        kind: task_assigned
      source: Manager
      level: planning
      scopes:
      - Line Control
      text: 'Job for {{ module }}: {{ task }}.'
    - id: job_in
      trigger:
        kind: task_assigned
      source: Manager
      level: planning
      text: 'New job: {{ task }}.'
    - id: call_line
      trigger:
        kind: call
      source: Operator
      text: '{{ module }} issues {{ call }}.'
    - id: lead_notified
      trigger:
        kind: outcome
        function: alert_to_supervisor
        outcome: sent
      source: Operator
      text: 'The shift lead is notified: {{ data.reason }}.'
    - id: cell_halted
      trigger:
        kind: outcome
        function: halt_cell
        outcome: stopped
      source: Operator
      text: '{{ module }} is halted.'
    - id: power_lost
      trigger:
        kind: fault
        fault: electrical
      text: The cell has lost power.
    - id: no_progress
      trigger:
        kind: timeout
        after: 120
      text: No progress for two minutes.
    expected_reactions:
      power_lost: alert_to_supervisor('power lost')
      no_progress: alert_to_supervisor('no progress on the job')
modules:
  bottling_cell:
    name: Filling Station
    role: responsible for filling, capping and checking one bottle at a time and for sending every bottle that fails the vision
      check to the reject lane
    capabilities:
    - fill, cap and check one bottle of '<product>'
    use:
    - cell_common
    origin:
    - 0.0
    - 0.0
    component_intro: 'The filling station has these parts:'
    components:
    - kind: conveyor
      id: infeed
      start:
      - 0.0
      - 0.0
      end:
      - 1.2
      - 0.0
      speed: 0.1
      feeds: palletizing_cell.K1
      description: The infeed belt carries bottles past the entry stop, the filler, the capper and the reject gate to the
        loading station.
    - kind: conveyor
      id: K2
      start:
      - 0.95
      - -0.05
      end:
      - 0.95
      - -0.5
      speed: 0.2
      description: The reject lane takes the bottles the reject gate pushes off the infeed belt to the reject bin.
    - kind: holder
      id: stop_1
      conveyor: infeed
      at: 0.15
      release_time: 2.0
      description: The entry stop holds each arriving bottle until the cell takes it.
    - kind: holder
      id: stop_2
      conveyor: infeed
      at: 0.45
      release_time: 2.0
      description: The fill stop holds the bottle under the filler.
    - kind: holder
      id: stop_4
      conveyor: infeed
      at: 0.75
      release_time: 2.0
      description: The cap stop holds the bottle under the capper and the vision camera.
    - kind: proximity_sensor
      id: PX1
      conveyor: infeed
      at: 0.15
      description: PX1 sees a bottle waiting at the entry stop.
    - kind: proximity_sensor
      id: PX2
      conveyor: infeed
      at: 0.45
      description: PX2 sees a bottle at the fill stop.
    - kind: proximity_sensor
      id: PX3
      conveyor: infeed
      at: 0.75
      description: PX3 sees a bottle at the cap stop.
    - kind: proximity_sensor
      id: PX4
      conveyor: K2
      at: 0.3
      description: PX4 sees a bottle in the reject lane.
    - kind: proximity_sensor
      id: PX5
      conveyor: infeed
      at: 1.15
      description: PX5 sees a bottle leaving for the loading station.
    - kind: process_machine
      id: filler
      process: filling
      holder: stop_2
      position:
      - 0.45
      - 0.15
      duration: 4.0
      description: The filler fills the bottle at the fill stop with the volume asked for.
    - kind: process_machine
      id: capper
      process: capping
      holder: stop_4
      position:
      - 0.75
      - 0.15
      duration: 3.0
      description: The capper screws a cap onto the bottle at the cap stop.
    - kind: process_machine
      id: camera
      process: vision_check
      holder: stop_4
      position:
      - 0.75
      - -0.15
      description: The vision camera checks the capped bottle at the cap stop (fill level, cap, label).
    - kind: switch
      id: diverter_21
      conveyor: infeed
      at: 0.95
      divert_to: K2
      diverting:
      - eject
      passing:
      - continue
      description: The reject gate pushes the next bottle into the reject lane when set to reject, or lets it pass.
    functions:
    - name: open_entry_stop
      description: Lower the entry stop for two seconds to let the waiting bottle in.
      effect:
        type: holder_release
        component: stop_1
    - name: open_dose_stop
      description: Lower the fill stop for two seconds to let the filled bottle go on.
      effect:
        type: holder_release
        component: stop_2
    - name: open_cap_stop
      description: Lower the cap stop for two seconds to let the checked bottle go on.
      effect:
        type: holder_release
        component: stop_4
    - name: dose_bottle
      description: Fill the bottle at the fill stop.
      params:
      - name: volume_ml
        type: int
        min: 100
        max: 1500
        typical:
        - 400
        description: Volume to fill in millilitres.
      examples:
      - dose_bottle(500)
      effect:
        type: machine_run
        component: filler
      stamps:
      - result: filled
        params:
        - volume_ml
    - name: screw_cap
      description: Screw a cap onto the bottle at the cap stop.
      params:
      - name: torque_ncm
        type: int
        min: 50
        max: 300
        typical:
        - 120
        description: Closing torque in newton centimetres.
      examples:
      - screw_cap(120)
      effect:
        type: machine_run
        component: capper
      stamps:
      - result: capped
        params:
        - torque_ncm
    - name: check_bottle
      description: Let the vision camera check the bottle at the cap stop.
      effect:
        type: machine_check
        component: camera
    - name: put_reject_barrier
      description: Set the reject gate for the next bottle.
      params:
      - name: action
        type: string
        enum:
        - eject
        - continue
        description: '"eject" sends the bottle to the reject lane, "continue" lets it go on to palletizing.'
      examples:
      - put_reject_barrier('continue')
      - put_reject_barrier('eject')
      effect:
        type: switch_set
        component: diverter_21
    events:
    - id: bottle_waiting
      trigger:
        kind: rising
        component: PX1
      text: PX1 sees a {{ object }} at the entry stop.
    - id: bottle_at_filler
      trigger:
        kind: rising
        component: PX2
      text: PX2 detects a {{ object }} at the fill stop.
    - id: bottle_at_capper
      trigger:
        kind: rising
        component: PX3
      text: PX3 reports a {{ object }} at the cap stop.
    - id: bottle_rejected
      trigger:
        kind: rising
        component: PX4
      text: PX4 sees a {{ object }} in the reject lane.
    - id: bottle_out
      trigger:
        kind: rising
        component: PX5
      text: PX5 reports a {{ object }} leaving for palletizing.
    - id: entry_open
      trigger:
        kind: outcome
        component: stop_1
        outcome: released
      text: The entry stop is open.
    - id: entry_stuck
      trigger:
        kind: outcome
        component: stop_1
        outcome: failed
      text: The entry stop does not open.
    - id: fill_stop_open
      trigger:
        kind: outcome
        component: stop_2
        outcome: released
      text: The fill stop is open.
    - id: fill_stop_stuck
      trigger:
        kind: outcome
        component: stop_2
        outcome: failed
      text: The fill stop fails to open.
    - id: cap_stop_open
      trigger:
        kind: outcome
        component: stop_4
        outcome: released
      text: The cap stop is open.
    - id: cap_stop_stuck
      trigger:
        kind: outcome
        component: stop_4
        outcome: failed
      text: The cap stop does not open.
    - id: filling
      trigger:
        kind: outcome
        function: dose_bottle
        outcome: started
      text: Filling {{ data.volume_ml }} ml.
    - id: filled
      trigger:
        kind: outcome
        function: dose_bottle
        outcome: finished
      text: The bottle is filled with {{ data.volume_ml }} ml.
    - id: fill_failed
      trigger:
        kind: outcome
        function: dose_bottle
        outcome: failed
      text: The filler stopped before the bottle was full.
    - id: capping
      trigger:
        kind: outcome
        function: screw_cap
        outcome: started
      text: The capper closes the bottle at {{ data.torque_ncm }} Ncm.
    - id: capped
      trigger:
        kind: outcome
        function: screw_cap
        outcome: finished
      text: The bottle is capped.
    - id: cap_failed
      trigger:
        kind: outcome
        function: screw_cap
        outcome: failed
      text: The capper failed.
    - id: check_passed
      trigger:
        kind: outcome
        function: check_bottle
        outcome: verified
      text: The vision check has passed the bottle.
    - id: check_failed
      trigger:
        kind: outcome
        function: check_bottle
        outcome: not_verified
      text: The vision check fails the bottle.
    - id: gate_set
      trigger:
        kind: outcome
        function: put_reject_barrier
        outcome: set
      text: The reject gate is set to {{ data.action }}.
    - id: gate_stuck
      trigger:
        kind: outcome
        function: put_reject_barrier
        outcome: failed
      text: The reject gate does not move.
    expected_reactions:
      entry_stuck: alert_to_supervisor('entry stop stuck')
      fill_stop_stuck: alert_to_supervisor('fill stop stuck')
      cap_stop_stuck: alert_to_supervisor('cap stop jammed')
      fill_failed: alert_to_supervisor('filler error')
      cap_failed: alert_to_supervisor('capper fault')
      gate_stuck: alert_to_supervisor('reject gate jammed')
    sop:
    - name: bottling
      title: One bottle through filling, capping and the vision check
      done:
      - bottle_out
      - bottle_rejected
      steps:
      - when: job_in
        do: open_entry_stop()
        text: When a new job arrives, lower the entry stop to take the waiting bottle in.
      - when: bottle_at_filler
        do: dose_bottle(400)
        text: Once PX2 sees the bottle at the fill stop, fill it with 400 ml.
      - when: filled
        do: open_dose_stop()
        text: When the bottle is filled, release the fill stop.
      - when: bottle_at_capper
        do: screw_cap(120)
        text: When PX3 sees the bottle at the cap stop, screw its cap on at 120 Ncm.
      - when: capped
        do: check_bottle()
        text: When the bottle is capped, let the vision camera check it.
      - when: check_passed
        do: put_reject_barrier('continue')
        text: When the vision check passes the bottle, set the eject gate to continue.
      - when: check_failed
        do: put_reject_barrier('eject')
        text: When the vision check fails the bottle, set the eject gate to eject.
      - when: gate_set
        do: open_cap_stop()
        text: When the reject gate is set, open the cap stop.
  palletizing_cell:
    name: Loading Station
    role: responsible for setting every good bottle that reaches its pick point onto a free place of the pallet
    capabilities:
    - palletize the bottle if it passes the check
    use:
    - cell_common
    origin:
    - 1.25
    - 0.0
    task_start: with_previous
    component_intro: 'The loading station has these parts:'
    components:
    - kind: conveyor
      id: K1
      start:
      - 0.0
      - 0.0
      end:
      - 0.5
      - 0.0
      speed: 0.1
      description: The pick belt takes bottles from the filling station to the pick stop.
    - kind: holder
      id: stop_3
      conveyor: K1
      at: 0.35
      release_time: 2.0
      description: The pick stop holds the bottle at the arm's pick point.
    - kind: proximity_sensor
      id: PX6
      conveyor: K1
      at: 0.35
      description: PX6 sees a bottle at the pick point.
    - kind: shelf_storage
      id: pallet
      origin:
      - 0.2
      - 0.35
      rows:
      - P
      columns:
      - 1
      - 2
      - 3
      - 4
      pitch: 0.08
      description: The pallet has four places, P_1 to P_4.
    - kind: robot_arm
      id: palletizer
      base:
      - 0.35
      - 0.18
      storage: pallet
      positions:
        pick_point:
          holder: stop_3
      pick_time: 2.0
      place_time: 1.5
      reset_time: 2.0
      description: The palletizing arm picks the bottle at the pick point and sets it onto a pallet place.
    functions:
    - name: locate_open_put
      description: Find a free place on the pallet.
      effect:
        type: query_free_shelf
        component: pallet
    - name: grab_bottle
      description: Let the arm pick the bottle at a position.
      params:
      - name: position
        type: string
        enum:
        - pick_point
        - P_1
        - P_2
        - P_3
        - P_4
        description: '''pick_point'' or a pallet place such as ''P_1''.'
      examples:
      - grab_bottle('pick_point')
      effect:
        type: arm_pick
        component: palletizer
    - name: put_bottle
      description: Let the arm set the bottle it holds onto a position.
      params:
      - name: position
        type: string
        enum:
        - pick_point
        - P_1
        - P_2
        - P_3
        - P_4
        description: '''pick_point'' or a pallet place such as ''P_1''.'
      examples:
      - put_bottle('P_1')
      effect:
        type: arm_place
        component: palletizer
    - name: home_arm
      description: Move the arm back to its home pose.
      effect:
        type: arm_reset
        component: palletizer
    events:
    - id: bottle_at_pick
      trigger:
        kind: rising
        component: PX6
      text: PX6 detects a {{ object }} at the pick point.
    - id: place_free
      trigger:
        kind: outcome
        function: locate_open_put
        outcome: found
      text: Pallet place {{ data.position }} is free.
    - id: pallet_full
      trigger:
        kind: outcome
        function: locate_open_put
        outcome: none
      text: The pallet is full.
    - id: picking
      trigger:
        kind: outcome
        function: grab_bottle
        outcome: started
      text: The arm reaches for the bottle at {{ data.position }}.
    - id: bottle_picked
      trigger:
        kind: outcome
        function: grab_bottle
        outcome: finished
      text: The arm holds the bottle from {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: grab_bottle
        outcome: failed
      text: The arm could not pick at {{ data.position }}.
    - id: bottle_placed
      trigger:
        kind: outcome
        function: put_bottle
        outcome: finished
      text: The bottle stands on pallet place {{ data.position }}.
    - id: place_failed
      trigger:
        kind: outcome
        function: put_bottle
        outcome: failed
      text: The arm could not place at {{ data.position }}.
    - id: arm_home
      trigger:
        kind: outcome
        function: home_arm
        outcome: finished
      text: The arm is home.
    interlocks:
    - id: arm_moving
      text: the palletizing arm is moving
      blocks:
      - grab_bottle
      - put_bottle
      - home_arm
      on_calls:
      - grab_bottle
      - put_bottle
      - home_arm
      until:
      - bottle_picked
      - pick_failed
      - bottle_placed
      - place_failed
      - arm_home
      timeout_s: 30
    expected_reactions:
      pallet_full: alert_to_supervisor('pallet full')
      pick_failed: alert_to_supervisor('arm pick error')
      place_failed: alert_to_supervisor('arm place failure')
    sop:
    - name: palletizing
      title: One good bottle onto the pallet
      done:
      - arm_home
      - bottling_cell.bottle_rejected
      steps:
      - when: bottle_at_pick
        do: locate_open_put()
        text: As soon as PX6 sees a bottle at the pick point, find a free pallet place.
      - when: place_free
        do: grab_bottle('pick_point')
        text: If a free place is known, make the arm pick the bottle at the pick point.
      - when: bottle_picked
        do: put_bottle('{{ memory.place_free.position }}')
        text: Once the arm holds the bottle, set it onto the free place.
      - when: bottle_placed
        do: home_arm()
        text: If the bottle stands on the pallet, move the arm home.
planning_examples:
- order: bottle two units of apple juice and palletize those that pass the check
  tasks:
  - module: bottling_cell
    task: fill, cap and check one bottle of 'apple juice'
  - module: palletizing_cell
    task: palletize the bottle if it passes the check
  - module: bottling_cell
    task: fill, cap and check one bottle of 'apple juice'
  - module: palletizing_cell
    task: palletize the bottle if it passes the check
agents:
  bottling_operator:
    role: operator
    module: bottling_cell
    model: default
  palletizing_operator:
    role: operator
    module: palletizing_cell
    model: default
  line_manager:
    role: manager
    subscription:
      include:
      - levels:
        - planning
  reporter:
    role: summarizer
    subscription:
      include:
      - {}
