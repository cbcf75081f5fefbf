# Plant variant gen_cell_5_v3505 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_cell_5_v3505
  description: A generated plant of family 'cell' (seed 5) that handles panels.
  clock_start: 06:00:00
  prompts: ../../../../prompts
  manager_scope: Line Office
models:
  default: local/gemma3-270m
objects:
  panel:
    id_prefix: panel
    shape: box
modules:
  work_bay:
    name: Work Bay
    role: responsible for taking one panel at a time through its stations to the pick cell
    capabilities:
    - process one panel of '<product>'
    origin:
    - 0.0
    - 0.0
    component_intro: 'The Work Bay has these parts:'
    components:
    - kind: conveyor
      id: main_belt
      start:
      - 0.0
      - 0.0
      end:
      - 0.75
      - 0.0
      speed: 0.15
      description: The main belt main_belt runs all the time and carries the panels past the stops.
      feeds: stacking_bay.pick_belt
    - kind: holder
      id: stop_c
      conveyor: main_belt
      at: 0.15
      release_time: 1.5
      description: The intake stop stop_c holds each panel until it is opened.
    - kind: proximity_sensor
      id: SN54
      conveyor: main_belt
      at: 0.15
      description: SN54 sees a panel at the intake stop.
    - kind: holder
      id: stop_d
      conveyor: main_belt
      at: 0.45
      release_time: 2.0
      description: The spray stop stop_d holds each panel until it is opened.
    - kind: proximity_sensor
      id: SN55
      conveyor: main_belt
      at: 0.45
      description: SN55 sees a panel at the spray stop.
    - kind: process_machine
      id: sprayer_24
      process: spraying
      holder: stop_d
      position:
      - 0.45
      - 0.15
      duration: 5.0
      description: The sprayer (spraying) works on the panel at stop_d.
    - kind: proximity_sensor
      id: SN56
      conveyor: main_belt
      at: 0.7
      description: SN56 sees a panel at the exit.
    functions:
    - name: report_problem
      description: Ask a human for help with a problem.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - report_problem('stop stuck')
      effect:
        type: alert
    - name: hard_stop
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: nothing_to_do
      description: 'Do nothing for now: wait for the next event.'
      effect:
        type: no_action
    - name: drop_stop_c
      description: Open the intake stop for 1.5 seconds to let the panel go on.
      effect:
        type: holder_release
        component: stop_c
    - name: drop_stop_d
      description: Open the spray stop for 2 seconds to let the panel go on.
      effect:
        type: holder_release
        component: stop_d
    - name: spray
      description: Let the sprayer spray the panel at stop_d.
      params:
      - name: finish
        type: string
        description: Lacquer finish.
        enum:
        - matt
        - satin
        - gloss
      - name: coats
        type: int
        description: Number of coats.
        min: 1
        max: 3
        typical:
        - 1
      examples:
      - spray('matt', 1)
      effect:
        type: machine_run
        component: sprayer_24
      stamps:
      - result: spraying
        params:
        - finish
        - coats
    - name: sprayer_24_verify_panel
      description: Verify that the panel at stop_d may be processed by the sprayer.
      effect:
        type: machine_check
        component: sprayer_24
    - name: sprayer_24_status
      description: Report whether the sprayer is ready.
      effect:
        type: machine_status
        component: sprayer_24
    events:
    - id: job_for
      trigger:
        kind: task_assigned
      text: 'Job for {{ module }}: {{ task }}.'
      source: Manager
      level: planning
      scopes:
      - Line Office
    - id: job_in
      trigger:
        kind: task_assigned
      text: 'New job: {{ task }}.'
      source: Manager
      level: planning
    - id: call_made
      trigger:
        kind: call
      text: '{{ module }} calls {{ call }}.'
      source: Operator
    - id: alerted
      trigger:
        kind: outcome
        function: report_problem
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: hard_stop
        outcome: stopped
      text: '{{ module }} is stopped.'
      source: Operator
    - id: power_lost
      trigger:
        kind: fault
        fault: electrical
      text: '{{ module }} has lost power.'
    - id: stalled
      trigger:
        kind: timeout
        after: 150
      text: No progress for 150 seconds.
    - id: intake_open
      trigger:
        kind: outcome
        component: stop_c
        outcome: released
      text: stop_c is open.
    - id: intake_stuck
      trigger:
        kind: outcome
        component: stop_c
        outcome: failed
      text: stop_c does not open.
    - id: at_intake
      trigger:
        kind: rising
        component: SN54
      text: 'SN54: a {{ object }} is at the intake stop.'
    - id: spray_open
      trigger:
        kind: outcome
        component: stop_d
        outcome: released
      text: stop_d is open.
    - id: spray_stuck
      trigger:
        kind: outcome
        component: stop_d
        outcome: failed
      text: stop_d does not open.
    - id: at_spray
      trigger:
        kind: rising
        component: SN55
      text: 'SN55: a {{ object }} is at the spray stop.'
    - id: spray_started
      trigger:
        kind: outcome
        function: spray
        outcome: started
      text: The sprayer starts ({{ data.finish }} {{ data.coats }}).
    - id: spray_done
      trigger:
        kind: outcome
        function: spray
        outcome: finished
      text: The sprayer is done.
    - id: spray_failed
      trigger:
        kind: outcome
        function: spray
        outcome: failed
      text: The sprayer failed.
    - id: spray_verified
      trigger:
        kind: outcome
        function: sprayer_24_verify_panel
        outcome: verified
      text: The panel is verified for the sprayer.
    - id: spray_not_verified
      trigger:
        kind: outcome
        function: sprayer_24_verify_panel
        outcome: not_verified
      text: The panel may not be processed by the sprayer.
    - id: spray_ready
      trigger:
        kind: outcome
        function: sprayer_24_status
        outcome: ready
      text: The sprayer is ready.
    - id: spray_not_ready
      trigger:
        kind: outcome
        function: sprayer_24_status
        outcome: not_ready
      text: The sprayer is not ready.
    - id: at_exit
      trigger:
        kind: rising
        component: SN56
      text: 'SN56: a {{ object }} is at the exit.'
    expected_reactions:
      power_lost: report_problem('power lost')
      stalled: report_problem('no progress')
      intake_stuck: report_problem('intake stop stuck')
      spray_stuck: report_problem('spray stop stuck')
      spray_failed: report_problem('sprayer failure')
      spray_not_verified: report_problem('panel not verified')
      spray_not_ready: report_problem('sprayer not ready')
    sop:
    - name: work_bay
      title: One panel through the Work Bay
      done:
      - at_exit
      steps:
      - when: at_intake
        do: drop_stop_c()
        text: When SN54 sees a panel at the intake stop, open stop_c to let it in.
      - when: at_spray
        do: sprayer_24_status()
        text: When SN55 sees the panel at the spray stop, check the status of the sprayer.
      - when: spray_ready
        do: sprayer_24_verify_panel()
        text: When the sprayer is ready, verify that it may be processed.
      - when: spray_verified
        do: spray('gloss', 2)
        text: When the panel is verified, spray it with a gloss finish and in 2 coats.
      - when: spray_done
        do: drop_stop_d()
        text: When the sprayer is done, open stop_d.
  stacking_bay:
    name: Stacking Bay
    role: responsible for setting every panel that reaches its pick stop onto a free place of the rack
    capabilities:
    - stack the panel onto the rack
    origin:
    - 0.8
    - 0.0
    task_start: with_previous
    component_intro: 'The Stacking Bay has these parts:'
    components:
    - kind: conveyor
      id: pick_belt
      start:
      - 0.0
      - 0.0
      end:
      - 0.5
      - 0.0
      speed: 0.15
      description: The pick belt pick_belt brings the panels from the Work Bay to the pick stop.
    - kind: holder
      id: stop_e
      conveyor: pick_belt
      at: 0.35
      release_time: 2.0
      description: The grip stop stop_e holds each panel until it is opened.
    - kind: proximity_sensor
      id: SN57
      conveyor: pick_belt
      at: 0.35
      description: SN57 sees a panel at the grip stop.
    - kind: shelf_storage
      id: rack
      origin:
      - 0.15
      - 0.33
      rows:
      - M
      - Z
      columns:
      - 10
      - 11
      - 12
      - 13
      - 14
      pitch: 0.08
      description: The rack rack has 10 places, M_10 to Z_14.
    - kind: robot_arm
      id: robot_arm_28
      base:
      - 0.35
      - 0.16
      storage: rack
      positions:
        pick_spot:
          holder: stop_e
      pick_time: 1.5
      place_time: 1.0
      reset_time: 1.5
      description: The arm robot_arm_28 picks the panel at the pick spot and sets it onto a place of rack.
    functions:
    - name: report_problem
      description: Ask a human for help with a problem.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - report_problem('belt jammed')
      effect:
        type: alert
    - name: hard_stop
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: nothing_to_do
      description: 'Do nothing for now: wait for the next event.'
      effect:
        type: no_action
    - name: drop_stop_e
      description: Open the grip stop for 2 seconds to let the panel go on.
      effect:
        type: holder_release
        component: stop_e
    - name: next_free_rack
      description: Find a free place on rack.
      effect:
        type: query_free_shelf
        component: rack
    - name: lift_panel
      description: Let the arm pick the panel at a position.
      params:
      - name: position
        type: string
        enum:
        - pick_spot
        - M_10
        - M_11
        - M_12
        - M_13
        - M_14
        - Z_10
        - Z_11
        - Z_12
        - Z_13
        - Z_14
        description: '''pick_spot'' or a place such as ''M_10''.'
      examples:
      - lift_panel('pick_spot')
      effect:
        type: arm_pick
        component: robot_arm_28
    - name: robot_arm_28_place
      description: Let the arm set the panel it holds onto a position.
      params:
      - name: position
        type: string
        enum:
        - pick_spot
        - M_10
        - M_11
        - M_12
        - M_13
        - M_14
        - Z_10
        - Z_11
        - Z_12
        - Z_13
        - Z_14
        description: '''pick_spot'' or a place such as ''M_10''.'
      examples:
      - robot_arm_28_place('Z_14')
      effect:
        type: arm_place
        component: robot_arm_28
    - name: park_robot_arm_28
      description: Move the arm back to its home pose.
      effect:
        type: arm_reset
        component: robot_arm_28
    events:
    - id: job_for
      trigger:
        kind: task_assigned
      text: 'Job for {{ module }}: {{ task }}.'
      source: Manager
      level: planning
      scopes:
      - Line Office
    - id: job_in
      trigger:
        kind: task_assigned
      text: 'Job: {{ task }}.'
      source: Manager
      level: planning
    - id: call_made
      trigger:
        kind: call
      text: '{{ module }} calls {{ call }}.'
      source: Operator
    - id: alerted
      trigger:
        kind: outcome
        function: report_problem
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: hard_stop
        outcome: stopped
      text: '{{ module }} is stopped.'
      source: Operator
    - id: power_lost
      trigger:
        kind: fault
        fault: electrical
      text: '{{ module }} has lost power.'
    - id: stalled
      trigger:
        kind: timeout
        after: 150
      text: No progress for 150 seconds.
    - id: grip_open
      trigger:
        kind: outcome
        component: stop_e
        outcome: released
      text: stop_e is open.
    - id: grip_stuck
      trigger:
        kind: outcome
        component: stop_e
        outcome: failed
      text: stop_e does not open.
    - id: at_grip
      trigger:
        kind: rising
        component: SN57
      text: 'SN57: a {{ object }} is at the grip stop.'
    - id: place_free
      trigger:
        kind: outcome
        function: next_free_rack
        outcome: found
      text: Place {{ data.position }} of rack is free.
    - id: storage_full
      trigger:
        kind: outcome
        function: next_free_rack
        outcome: none
      text: rack is full.
    - id: picked
      trigger:
        kind: outcome
        function: lift_panel
        outcome: finished
      text: The arm holds the panel from {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: lift_panel
        outcome: failed
      text: The arm could not pick at {{ data.position }}.
    - id: placed
      trigger:
        kind: outcome
        function: robot_arm_28_place
        outcome: finished
      text: The panel is on place {{ data.position }}.
    - id: place_failed
      trigger:
        kind: outcome
        function: robot_arm_28_place
        outcome: failed
      text: The arm could not place at {{ data.position }}.
    - id: arm_home
      trigger:
        kind: outcome
        function: park_robot_arm_28
        outcome: finished
      text: The arm is home.
    interlocks:
    - id: arm_moving
      text: the arm is moving
      blocks:
      - lift_panel
      - robot_arm_28_place
      - park_robot_arm_28
      on_calls:
      - lift_panel
      - robot_arm_28_place
      - park_robot_arm_28
      until:
      - picked
      - pick_failed
      - placed
      - place_failed
      - arm_home
      timeout_s: 30
    expected_reactions:
      power_lost: report_problem('power lost')
      stalled: report_problem('no progress')
      grip_stuck: report_problem('grip stop stuck')
      storage_full: report_problem('rack full')
      pick_failed: report_problem('arm pick error')
      place_failed: report_problem('arm place error')
    sop:
    - name: stacking_bay
      title: One panel through the Stacking Bay
      done:
      - arm_home
      steps:
      - when: at_grip
        do: next_free_rack()
        text: When SN57 sees a panel at the grip stop, find a free place on rack.
      - when: place_free
        do: lift_panel('pick_spot')
        text: When a free place is known, let the arm pick the panel at the pick_spot.
      - when: picked
        do: robot_arm_28_place('{{ memory.place_free.position }}')
        text: When the arm holds the panel, set it onto the free place.
      - when: placed
        do: park_robot_arm_28()
        text: When the panel is on its place, move the arm home.
planning_examples:
- order: process and stack two panels of walnut lid
  tasks:
  - module: work_bay
    task: process one panel of 'walnut lid'
  - module: stacking_bay
    task: stack the panel onto the rack
  - module: work_bay
    task: process one panel of 'walnut lid'
  - module: stacking_bay
    task: stack the panel onto the rack
agents:
  work_bay_operator:
    role: operator
    module: work_bay
    model: default
  stacking_bay_operator:
    role: operator
    module: stacking_bay
    model: default
  manager:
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
