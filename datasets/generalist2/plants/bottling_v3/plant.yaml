# Plant variant bottling_v3 (shopfloor plant mutate); edits in variant.json.
plant:
  name: bottling_v3
  description: 'A bottling line: the bottling cell fills, caps and checks each bottle and sends bad ones through the reject
    gate; the palletizing cell sets the good ones onto a pallet.'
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
    - name: stand_by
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
    name: Bottling Cell
    role: responsible for filling, capping and checking one bottle at a time and for sending every bottle that fails the vision
      check to the reject lane
    capabilities:
    - fill, cap and check one bottle of '<product>'
    use:
    - cell_common
    origin:
    - 0.0
    - 0.0
    component_intro: 'The bottling cell has these parts:'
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
      description: The infeed belt carries bottles past the entry stop, the filler, the capper and the reject gate to the
        palletizing cell.
    - kind: conveyor
      id: reject_lane
      start:
      - 0.95
      - -0.05
      end:
      - 0.95
      - -0.5
      speed: 0.2
      description: The reject lane takes the bottles the reject gate pushes off the infeed belt to the reject bin.
    - kind: holder
      id: entry_stop
      conveyor: infeed
      at: 0.15
      release_time: 2.0
      description: The entry stop holds each arriving bottle until the cell takes it.
    - kind: holder
      id: stop_22
      conveyor: infeed
      at: 0.45
      release_time: 2.0
      description: The fill stop holds the bottle under the filler.
    - kind: holder
      id: stop_21
      conveyor: infeed
      at: 0.75
      release_time: 2.0
      description: The cap stop holds the bottle under the capper and the vision camera.
    - kind: proximity_sensor
      id: PX12
      conveyor: infeed
      at: 0.15
      description: PX12 sees a bottle waiting at the entry stop.
    - kind: proximity_sensor
      id: PX13
      conveyor: infeed
      at: 0.45
      description: PX13 sees a bottle at the fill stop.
    - kind: proximity_sensor
      id: PX14
      conveyor: infeed
      at: 0.75
      description: PX14 sees a bottle at the cap stop.
    - kind: proximity_sensor
      id: PX11
      conveyor: reject_lane
      at: 0.3
      description: PX11 sees a bottle in the reject lane.
    - kind: proximity_sensor
      id: PX15
      conveyor: infeed
      at: 1.15
      description: PX15 sees a bottle leaving for the palletizing cell.
    - kind: process_machine
      id: filler
      process: filling
      holder: stop_22
      position:
      - 0.45
      - 0.15
      duration: 4.0
      description: The filler fills the bottle at the fill stop with the volume asked for.
    - kind: process_machine
      id: capper
      process: capping
      holder: stop_21
      position:
      - 0.75
      - 0.15
      duration: 3.0
      description: The capper screws a cap onto the bottle at the cap stop.
    - kind: process_machine
      id: camera
      process: vision_check
      holder: stop_21
      position:
      - 0.75
      - -0.15
      description: The vision camera checks the capped bottle at the cap stop (fill level, cap, label).
    - kind: switch
      id: gate_a
      conveyor: infeed
      at: 0.95
      divert_to: reject_lane
      diverting:
      - eject
      passing:
      - accept
      description: The reject gate pushes the next bottle into the reject lane when set to reject, or lets it pass.
    functions:
    - name: open_entry_stop
      description: Lower the entry stop for two seconds to let the waiting bottle in.
      effect:
        type: holder_release
        component: entry_stop
    - name: open_dose_stop
      description: Lower the fill stop for two seconds to let the filled bottle go on.
      effect:
        type: holder_release
        component: stop_22
    - name: open_cap_stop
      description: Lower the cap stop for two seconds to let the checked bottle go on.
      effect:
        type: holder_release
        component: stop_21
    - name: dose_bottle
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
    - name: switch_reject_flap
      description: Set the reject gate for the next bottle.
      params:
      - name: action
        type: string
        enum:
        - eject
        - accept
        description: '"eject" sends the bottle to the reject lane, "accept" lets it go on to palletizing.'
      examples:
      - switch_reject_flap('accept')
      - switch_reject_flap('eject')
      effect:
        type: switch_set
        component: gate_a
    events:
    - id: bottle_waiting
      trigger:
        kind: rising
        component: PX12
      text: PX12 detects a {{ object }} at the entry stop.
    - id: bottle_at_filler
      trigger:
        kind: rising
        component: PX13
      text: PX13 detects a {{ object }} at the fill stop.
    - id: bottle_at_capper
      trigger:
        kind: rising
        component: PX14
      text: PX14 detects a {{ object }} at the cap stop.
    - id: bottle_rejected
      trigger:
        kind: rising
        component: PX11
      text: PX11 sees a {{ object }} in the reject lane.
    - id: bottle_out
      trigger:
        kind: rising
        component: PX15
      text: PX15 detects a {{ object }} leaving for palletizing.
    - id: entry_open
      trigger:
        kind: outcome
        component: entry_stop
        outcome: released
      text: The entry stop has opened.
    - id: entry_stuck
      trigger:
        kind: outcome
        component: entry_stop
        outcome: failed
      text: The entry stop is stuck.
    - id: fill_stop_open
      trigger:
        kind: outcome
        component: stop_22
        outcome: released
      text: The fill stop is released.
    - id: fill_stop_stuck
      trigger:
        kind: outcome
        component: stop_22
        outcome: failed
      text: The fill stop is stuck.
    - id: cap_stop_open
      trigger:
        kind: outcome
        component: stop_21
        outcome: released
      text: The cap stop is released.
    - id: cap_stop_stuck
      trigger:
        kind: outcome
        component: stop_21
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
      text: The vision check passes the bottle.
    - id: check_failed
      trigger:
        kind: outcome
        function: check_bottle
        outcome: not_verified
      text: The vision check fails the bottle.
    - id: gate_set
      trigger:
        kind: outcome
        function: switch_reject_flap
        outcome: set
      text: The reject gate is set to {{ data.action }}.
    - id: gate_stuck
      trigger:
        kind: outcome
        function: switch_reject_flap
        outcome: failed
      text: The reject gate does not move.
    expected_reactions:
      entry_stuck: alert_to_supervisor('entry stop stuck')
      fill_stop_stuck: alert_to_supervisor('fill stop blocked')
      cap_stop_stuck: alert_to_supervisor('cap stop stuck')
      fill_failed: alert_to_supervisor('filler failure')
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
        do: open_entry_stop()
        text: If a new job arrives, open the entry stop to take the waiting bottle in.
      - when: bottle_at_filler
        do: dose_bottle(500)
        text: When PX13 sees the bottle at the fill stop, fill it with 500 ml.
      - when: filled
        do: open_dose_stop()
        text: As soon as the bottle is filled, open the fill stop.
      - when: bottle_at_capper
        do: screw_cap(120)
        text: When PX14 sees the bottle at the cap stop, screw its cap on at 120 Ncm.
      - when: capped
        do: check_bottle()
        text: Once the bottle is capped, let the vision camera check it.
      - when: check_passed
        do: switch_reject_flap('accept')
        text: If the vision check passes the bottle, set the eject gate to accept.
      - when: check_failed
        do: switch_reject_flap('eject')
        text: When the vision check fails the bottle, set the eject gate to eject.
      - when: gate_set
        do: open_cap_stop()
        text: When the reject gate is set, open the cap stop.
planning_examples: []
agents:
  bottling_operator:
    role: operator
    module: bottling_cell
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
