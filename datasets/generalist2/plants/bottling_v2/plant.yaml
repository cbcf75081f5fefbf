# Plant variant bottling_v2 (shopfloor plant mutate); edits in variant.json.
plant:
  name: bottling_v2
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
    - name: idle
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
      feeds: palletizing_cell.belt_a
      description: The infeed belt carries bottles past the entry stop, the filler, the capper and the reject gate to the
        loading station.
    - kind: conveyor
      id: belt_b
      start:
      - 0.95
      - -0.05
      end:
      - 0.95
      - -0.5
      speed: 0.2
      description: The reject lane takes the bottles the reject gate pushes off the infeed belt to the reject bin.
    - kind: holder
      id: clamp_c
      conveyor: infeed
      at: 0.15
      release_time: 2.0
      description: The entry stop holds each arriving bottle until the cell takes it.
    - kind: holder
      id: clamp_d
      conveyor: infeed
      at: 0.45
      release_time: 2.0
      description: The fill stop holds the bottle under the filler.
    - kind: holder
      id: clamp_a
      conveyor: infeed
      at: 0.75
      release_time: 2.0
      description: The cap stop holds the bottle under the capper and the vision camera.
    - kind: proximity_sensor
      id: B13
      conveyor: infeed
      at: 0.15
      description: B13 sees a bottle waiting at the entry stop.
    - kind: proximity_sensor
      id: B14
      conveyor: infeed
      at: 0.45
      description: B14 sees a bottle at the fill stop.
    - kind: proximity_sensor
      id: B11
      conveyor: infeed
      at: 0.75
      description: B11 sees a bottle at the cap stop.
    - kind: proximity_sensor
      id: B15
      conveyor: belt_b
      at: 0.3
      description: B15 sees a bottle in the reject lane.
    - kind: proximity_sensor
      id: B12
      conveyor: infeed
      at: 1.15
      description: B12 sees a bottle leaving for the loading station.
    - kind: process_machine
      id: filler
      process: filling
      holder: clamp_d
      position:
      - 0.45
      - 0.15
      duration: 4.0
      description: The filler fills the bottle at the fill stop with the volume asked for.
    - kind: process_machine
      id: capper
      process: capping
      holder: clamp_a
      position:
      - 0.75
      - 0.15
      duration: 3.0
      description: The capper screws a cap onto the bottle at the cap stop.
    - kind: process_machine
      id: camera
      process: vision_check
      holder: clamp_a
      position:
      - 0.75
      - -0.15
      description: The vision camera checks the capped bottle at the cap stop (fill level, cap, label).
    - kind: switch
      id: diverter_1
      conveyor: infeed
      at: 0.95
      divert_to: belt_b
      diverting:
      - eject
      passing:
      - continue
      description: The reject gate pushes the next bottle into the reject lane when set to reject, or lets it pass.
    functions:
    - name: lift_entry_stop
      description: Lower the entry stop for two seconds to let the waiting bottle in.
      effect:
        type: holder_release
        component: clamp_c
    - name: lift_fill_stop
      description: Lower the fill stop for two seconds to let the filled bottle go on.
      effect:
        type: holder_release
        component: clamp_d
    - name: lift_cap_stop
      description: Lower the cap stop for two seconds to let the checked bottle go on.
      effect:
        type: holder_release
        component: clamp_a
    - name: fill_container
      description: Fill the bottle at the fill stop.
      params:
      - name: volume_ml
        type: int
        min: 100
        max: 1500
        typical:
        - 500
        description: Volume to fill in millilitres.
      examples:
      - fill_container(500)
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
    - name: set_reject_gate
      description: Set the reject gate for the next bottle.
      params:
      - name: action
        type: string
        enum:
        - eject
        - continue
        description: '"eject" sends the bottle to the reject lane, "continue" lets it go on to palletizing.'
      examples:
      - set_reject_gate('continue')
      - set_reject_gate('eject')
      effect:
        type: switch_set
        component: diverter_1
    events:
    - id: bottle_waiting
      trigger:
        kind: rising
        component: B13
      text: B13 detects a {{ object }} at the entry stop.
    - id: bottle_at_filler
      trigger:
        kind: rising
        component: B14
      text: B14 detects a {{ object }} at the fill stop.
    - id: bottle_at_capper
      trigger:
        kind: rising
        component: B11
      text: B11 sees a {{ object }} at the cap stop.
    - id: bottle_rejected
      trigger:
        kind: rising
        component: B15
      text: B15 reports a {{ object }} in the reject lane.
    - id: bottle_out
      trigger:
        kind: rising
        component: B12
      text: B12 sees a {{ object }} leaving for palletizing.
    - id: entry_open
      trigger:
        kind: outcome
        component: clamp_c
        outcome: released
      text: The entry stop is open.
    - id: entry_stuck
      trigger:
        kind: outcome
        component: clamp_c
        outcome: failed
      text: The entry stop fails to open.
    - id: fill_stop_open
      trigger:
        kind: outcome
        component: clamp_d
        outcome: released
      text: The fill stop is open.
    - id: fill_stop_stuck
      trigger:
        kind: outcome
        component: clamp_d
        outcome: failed
      text: The fill stop is stuck.
    - id: cap_stop_open
      trigger:
        kind: outcome
        component: clamp_a
        outcome: released
      text: The cap stop has opened.
    - id: cap_stop_stuck
      trigger:
        kind: outcome
        component: clamp_a
        outcome: failed
      text: The cap stop does not open.
    - id: filling
      trigger:
        kind: outcome
        function: fill_container
        outcome: started
      text: Filling {{ data.volume_ml }} ml.
    - id: filled
      trigger:
        kind: outcome
        function: fill_container
        outcome: finished
      text: The bottle is filled with {{ data.volume_ml }} ml.
    - id: fill_failed
      trigger:
        kind: outcome
        function: fill_container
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
        function: set_reject_gate
        outcome: set
      text: The reject gate is set to {{ data.action }}.
    - id: gate_stuck
      trigger:
        kind: outcome
        function: set_reject_gate
        outcome: failed
      text: The reject gate does not move.
    expected_reactions:
      entry_stuck: alert_to_supervisor('entry stop stuck')
      fill_stop_stuck: alert_to_supervisor('fill stop jammed')
      cap_stop_stuck: alert_to_supervisor('cap stop stuck')
      fill_failed: alert_to_supervisor('filler fault')
      cap_failed: alert_to_supervisor('capper failure')
      gate_stuck: alert_to_supervisor('reject gate jammed')
    sop:
    - name: bottling
      title: One bottle through filling, capping and the vision check
      done:
      - bottle_out
      - bottle_rejected
      steps:
      - when: job_in
        do: lift_entry_stop()
        text: When a new job arrives, open the entry stop to take the waiting bottle in.
      - when: bottle_at_filler
        do: fill_container(500)
        text: When B14 sees the bottle at the fill stop, fill it with 500 ml.
      - when: filled
        do: lift_fill_stop()
        text: When the bottle is filled, open the fill stop.
      - when: bottle_at_capper
        do: screw_cap(120)
        text: If B11 sees the bottle at the cap stop, screw its cap on at 120 Ncm.
      - when: capped
        do: check_bottle()
        text: If the bottle is capped, let the vision camera check it.
      - when: check_passed
        do: set_reject_gate('continue')
        text: When the vision check passes the bottle, set the eject gate to continue.
      - when: check_failed
        do: set_reject_gate('eject')
        text: When the vision check fails the bottle, set the eject gate to eject.
      - when: gate_set
        do: lift_cap_stop()
        text: After the reject gate is set, release the cap stop.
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
      id: belt_a
      start:
      - 0.0
      - 0.0
      end:
      - 0.5
      - 0.0
      speed: 0.1
      description: The pick belt takes bottles from the filling station to the pick stop.
    - kind: holder
      id: clamp_b
      conveyor: belt_a
      at: 0.35
      release_time: 2.0
      description: The pick stop holds the bottle at the arm's pick point.
    - kind: proximity_sensor
      id: PX6
      conveyor: belt_a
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
          holder: clamp_b
      pick_time: 2.0
      place_time: 1.5
      reset_time: 2.0
      description: The palletizing arm picks the bottle at the pick point and sets it onto a pallet place.
    functions:
    - name: find_free_place
      description: Find a free place on the pallet.
      effect:
        type: query_free_shelf
        component: pallet
    - name: grab_container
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
      - grab_container('pick_point')
      effect:
        type: arm_pick
        component: palletizer
    - name: set_container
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
      - set_container('P_1')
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
      text: PX6 sees a {{ object }} at the pick point.
    - id: place_free
      trigger:
        kind: outcome
        function: find_free_place
        outcome: found
      text: Pallet place {{ data.position }} is free.
    - id: pallet_full
      trigger:
        kind: outcome
        function: find_free_place
        outcome: none
      text: The pallet is full.
    - id: picking
      trigger:
        kind: outcome
        function: grab_container
        outcome: started
      text: The arm reaches for the bottle at {{ data.position }}.
    - id: bottle_picked
      trigger:
        kind: outcome
        function: grab_container
        outcome: finished
      text: The arm holds the bottle from {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: grab_container
        outcome: failed
      text: The arm could not pick at {{ data.position }}.
    - id: bottle_placed
      trigger:
        kind: outcome
        function: set_container
        outcome: finished
      text: The bottle stands on pallet place {{ data.position }}.
    - id: place_failed
      trigger:
        kind: outcome
        function: set_container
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
      - grab_container
      - set_container
      - home_arm
      on_calls:
      - grab_container
      - set_container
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
      place_failed: alert_to_supervisor('arm place error')
    sop:
    - name: palletizing
      title: One good bottle onto the pallet
      done:
      - arm_home
      - bottling_cell.bottle_rejected
      steps:
      - when: bottle_at_pick
        do: find_free_place()
        text: As soon as PX6 sees a bottle at the pick point, find a free pallet place.
      - when: place_free
        do: grab_container('pick_point')
        text: As soon as a free place is known, have the arm pick the bottle at the pick point.
      - when: bottle_picked
        do: set_container('{{ memory.place_free.position }}')
        text: If the arm holds the bottle, set it onto the free place.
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
