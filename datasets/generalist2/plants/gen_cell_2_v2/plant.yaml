# Plant variant gen_cell_2_v2 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_cell_2_v2
  description: A generated plant of family 'cell' (seed 2) that handles boards.
  clock_start: 06:00:00
  prompts: ../../../../prompts
  manager_scope: Shift Desk
models:
  default: local/gemma3-270m
objects:
  board:
    id_prefix: board
    shape: box
modules:
  finishing_lane:
    name: Finishing Lane
    role: responsible for taking one board at a time through its stations to the pick cell
    capabilities:
    - process one board of '<product>'
    origin:
    - 0.0
    - 0.0
    component_intro: 'The Finishing Lane has these parts:'
    components:
    - kind: conveyor
      id: belt_a
      start:
      - 0.0
      - 0.0
      end:
      - 1.05
      - 0.0
      speed: 0.08
      description: The main belt belt_a runs all the time and carries the boards past the stops.
      feeds: packing_bay.belt_b
    - kind: holder
      id: stop_24
      conveyor: belt_a
      at: 0.15
      release_time: 1.5
      description: The buffer stop stop_24 holds each board until it is opened.
    - kind: proximity_sensor
      id: B25
      conveyor: belt_a
      at: 0.15
      description: B25 sees a board at the buffer stop.
    - kind: holder
      id: stop_21
      conveyor: belt_a
      at: 0.45
      release_time: 2.0
      description: The coat stop stop_21 holds each board until it is opened.
    - kind: proximity_sensor
      id: B23
      conveyor: belt_a
      at: 0.45
      description: B23 sees a board at the coat stop.
    - kind: process_machine
      id: M58
      process: coating
      holder: stop_21
      position:
      - 0.45
      - 0.15
      duration: 4.0
      description: The coater (coating) works on the board at stop_21.
    - kind: holder
      id: stop_22
      conveyor: belt_a
      at: 0.75
      release_time: 1.5
      description: The oven stop stop_22 holds each board until it is opened.
    - kind: proximity_sensor
      id: B22
      conveyor: belt_a
      at: 0.75
      description: B22 sees a board at the oven stop.
    - kind: process_machine
      id: M63
      process: reflow
      holder: stop_22
      position:
      - 0.75
      - -0.15
      duration: 2.0
      description: The reflow oven (reflow) works on the board at stop_22.
    - kind: proximity_sensor
      id: B24
      conveyor: belt_a
      at: 1.0
      description: B24 sees a board at the exit.
    functions:
    - name: flag_issue
      description: Tell a person about a problem that needs help.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - flag_issue('belt jammed')
      effect:
        type: alert
    - name: abort_all
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: hold_on
      description: Nothing to do now (an object is on its way, a machine is busy).
      effect:
        type: no_action
    - name: lift_stop_24
      description: Open the buffer stop for 1.5 seconds to let the board go on.
      effect:
        type: holder_release
        component: stop_24
    - name: lift_stop_21
      description: Open the coat stop for 2 seconds to let the board go on.
      effect:
        type: holder_release
        component: stop_21
    - name: coat_board_now
      description: Let the coater coat the board at stop_21.
      params:
      - name: layers
        type: int
        description: Number of coating layers.
        min: 1
        max: 4
        typical:
        - 1
      examples:
      - coat_board_now(1)
      effect:
        type: machine_run
        component: M58
      stamps:
      - result: coating
        params:
        - layers
    - name: lift_stop_22
      description: Open the oven stop for 1.5 seconds to let the board go on.
      effect:
        type: holder_release
        component: stop_22
    - name: reflow_board_now
      description: Let the reflow oven reflow the board at stop_22.
      params:
      - name: peak_c
        type: int
        description: Peak temperature.
        min: 225
        max: 255
        typical:
        - 240
      examples:
      - reflow_board_now(240)
      effect:
        type: machine_run
        component: M63
      stamps:
      - result: reflow
        params:
        - peak_c
    - name: M63_confirm_board
      description: Verify that the board at stop_22 may be processed by the reflow oven.
      effect:
        type: machine_check
        component: M63
    - name: M63_status
      description: Report whether the reflow oven is ready.
      effect:
        type: machine_status
        component: M63
    events:
    - id: job_for
      trigger:
        kind: task_assigned
      text: 'Job for {{ module }}: {{ task }}.'
      source: Manager
      level: planning
      scopes:
      - Shift Desk
    - id: job_in
      trigger:
        kind: task_assigned
      text: 'New job: {{ task }}.'
      source: Manager
      level: planning
    - id: call_made
      trigger:
        kind: call
      text: '{{ module }} issues {{ call }}.'
      source: Operator
    - id: alerted
      trigger:
        kind: outcome
        function: flag_issue
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: abort_all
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
        after: 120
      text: No progress for 120 seconds.
    - id: buffer_open
      trigger:
        kind: outcome
        component: stop_24
        outcome: released
      text: stop_24 is open.
    - id: buffer_stuck
      trigger:
        kind: outcome
        component: stop_24
        outcome: failed
      text: stop_24 does not open.
    - id: at_buffer
      trigger:
        kind: rising
        component: B25
      text: 'B25: a {{ object }} is at the buffer stop.'
    - id: coat_open
      trigger:
        kind: outcome
        component: stop_21
        outcome: released
      text: stop_21 is open.
    - id: coat_stuck
      trigger:
        kind: outcome
        component: stop_21
        outcome: failed
      text: stop_21 does not open.
    - id: at_coat
      trigger:
        kind: rising
        component: B23
      text: 'B23: a {{ object }} is at the coat stop.'
    - id: coat_started
      trigger:
        kind: outcome
        function: coat_board_now
        outcome: started
      text: The coater starts ({{ data.layers }}).
    - id: coat_done
      trigger:
        kind: outcome
        function: coat_board_now
        outcome: finished
      text: The coater is done.
    - id: coat_failed
      trigger:
        kind: outcome
        function: coat_board_now
        outcome: failed
      text: The coater failed.
    - id: oven_open
      trigger:
        kind: outcome
        component: stop_22
        outcome: released
      text: stop_22 is open.
    - id: oven_stuck
      trigger:
        kind: outcome
        component: stop_22
        outcome: failed
      text: stop_22 does not open.
    - id: at_oven
      trigger:
        kind: rising
        component: B22
      text: 'B22: a {{ object }} is at the oven stop.'
    - id: oven_started
      trigger:
        kind: outcome
        function: reflow_board_now
        outcome: started
      text: The reflow oven starts ({{ data.peak_c }}).
    - id: oven_done
      trigger:
        kind: outcome
        function: reflow_board_now
        outcome: finished
      text: The reflow oven is done.
    - id: oven_failed
      trigger:
        kind: outcome
        function: reflow_board_now
        outcome: failed
      text: The reflow oven failed.
    - id: oven_verified
      trigger:
        kind: outcome
        function: M63_confirm_board
        outcome: verified
      text: The board is verified for the reflow oven.
    - id: oven_not_verified
      trigger:
        kind: outcome
        function: M63_confirm_board
        outcome: not_verified
      text: The board may not be processed by the reflow oven.
    - id: oven_ready
      trigger:
        kind: outcome
        function: M63_status
        outcome: ready
      text: The reflow oven is ready.
    - id: oven_not_ready
      trigger:
        kind: outcome
        function: M63_status
        outcome: not_ready
      text: The reflow oven is not ready.
    - id: at_exit
      trigger:
        kind: rising
        component: B24
      text: 'B24: a {{ object }} is at the exit.'
    expected_reactions:
      power_lost: flag_issue('power lost')
      stalled: flag_issue('no progress')
      buffer_stuck: flag_issue('buffer stop stuck')
      coat_stuck: flag_issue('coat stop stuck')
      coat_failed: flag_issue('coater failure')
      oven_stuck: flag_issue('oven stop stuck')
      oven_failed: flag_issue('reflow oven failure')
      oven_not_verified: flag_issue('board not verified')
      oven_not_ready: flag_issue('reflow oven not ready')
    sop:
    - name: finishing_lane
      title: One board through the Finishing Lane
      done:
      - at_exit
      steps:
      - when: at_buffer
        do: lift_stop_24()
        text: When B25 sees a board at the buffer stop, open stop_24 to let it in.
      - when: at_coat
        do: coat_board_now(4)
        text: When B23 sees the board at the coat stop, coat it with 4 layers.
      - when: coat_done
        do: lift_stop_21()
        text: When the coater is done, open stop_21.
      - when: at_oven
        do: M63_status()
        text: When B22 sees the board at the oven stop, check the status of the reflow oven.
      - when: oven_ready
        do: M63_confirm_board()
        text: When the reflow oven is ready, verify that it may be processed.
      - when: oven_verified
        do: reflow_board_now(255)
        text: When the board is verified, reflow it at a peak of 255 degrees C.
      - when: oven_done
        do: lift_stop_22()
        text: When the reflow oven is done, open stop_22.
  packing_bay:
    name: Packing Bay
    role: responsible for setting every board that reaches its pick stop onto a free place of the magazine
    capabilities:
    - stack the board onto the magazine
    origin:
    - 1.1
    - 0.0
    task_start: with_previous
    component_intro: 'The Packing Bay has these parts:'
    components:
    - kind: conveyor
      id: belt_b
      start:
      - 0.0
      - 0.0
      end:
      - 0.5
      - 0.0
      speed: 0.08
      description: The pick belt belt_b brings the boards from the Finishing Lane to the pick stop.
    - kind: holder
      id: stop_23
      conveyor: belt_b
      at: 0.35
      release_time: 1.5
      description: The grip stop stop_23 holds each board until it is opened.
    - kind: proximity_sensor
      id: B21
      conveyor: belt_b
      at: 0.35
      description: B21 sees a board at the grip stop.
    - kind: shelf_storage
      id: magazine
      origin:
      - 0.15
      - 0.33
      rows:
      - W
      columns:
      - 10
      - 11
      - 12
      - 13
      - 14
      pitch: 0.08
      description: The magazine magazine has 5 places, W_10 to W_14.
    - kind: robot_arm
      id: robot_arm_65
      base:
      - 0.35
      - 0.16
      storage: magazine
      positions:
        pick_point:
          holder: stop_23
      pick_time: 1.5
      place_time: 1.0
      reset_time: 2.0
      description: The arm robot_arm_65 picks the board at the pick point and sets it onto a place of magazine.
    functions:
    - name: flag_issue
      description: Tell a person about a problem that needs help.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - flag_issue('machine fault')
      effect:
        type: alert
    - name: abort_all
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: hold_on
      description: Nothing to do now (an object is on its way, a machine is busy).
      effect:
        type: no_action
    - name: lift_stop_23
      description: Open the grip stop for 1.5 seconds to let the board go on.
      effect:
        type: holder_release
        component: stop_23
    - name: next_open_magazine
      description: Find a free place on magazine.
      effect:
        type: query_free_shelf
        component: magazine
    - name: lift_board
      description: Let the arm pick the board at a position.
      params:
      - name: position
        type: string
        enum:
        - pick_point
        - W_10
        - W_11
        - W_12
        - W_13
        - W_14
        description: '''pick_point'' or a place such as ''W_10''.'
      examples:
      - lift_board('pick_point')
      effect:
        type: arm_pick
        component: robot_arm_65
    - name: robot_arm_65_place
      description: Let the arm set the board it holds onto a position.
      params:
      - name: position
        type: string
        enum:
        - pick_point
        - W_10
        - W_11
        - W_12
        - W_13
        - W_14
        description: '''pick_point'' or a place such as ''W_10''.'
      examples:
      - robot_arm_65_place('W_14')
      effect:
        type: arm_place
        component: robot_arm_65
    - name: home_gripper_picker_65
      description: Move the arm back to its home pose.
      effect:
        type: arm_reset
        component: robot_arm_65
    events:
    - id: job_for
      trigger:
        kind: task_assigned
      text: 'Job for {{ module }}: {{ task }}.'
      source: Manager
      level: planning
      scopes:
      - Shift Desk
    - id: job_in
      trigger:
        kind: task_assigned
      text: 'Job: {{ task }}.'
      source: Manager
      level: planning
    - id: call_made
      trigger:
        kind: call
      text: '{{ module }} issues {{ call }}.'
      source: Operator
    - id: alerted
      trigger:
        kind: outcome
        function: flag_issue
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: abort_all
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
        after: 120
      text: No progress for 120 seconds.
    - id: grip_open
      trigger:
        kind: outcome
        component: stop_23
        outcome: released
      text: stop_23 is open.
    - id: grip_stuck
      trigger:
        kind: outcome
        component: stop_23
        outcome: failed
      text: stop_23 does not open.
    - id: at_grip
      trigger:
        kind: rising
        component: B21
      text: 'B21: a {{ object }} is at the grip stop.'
    - id: place_free
      trigger:
        kind: outcome
        function: next_open_magazine
        outcome: found
      text: Place {{ data.position }} of magazine is free.
    - id: storage_full
      trigger:
        kind: outcome
        function: next_open_magazine
        outcome: none
      text: magazine is full.
    - id: picked
      trigger:
        kind: outcome
        function: lift_board
        outcome: finished
      text: The arm holds the board from {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: lift_board
        outcome: failed
      text: The arm could not pick at {{ data.position }}.
    - id: placed
      trigger:
        kind: outcome
        function: robot_arm_65_place
        outcome: finished
      text: The board is on place {{ data.position }}.
    - id: place_failed
      trigger:
        kind: outcome
        function: robot_arm_65_place
        outcome: failed
      text: The arm could not place at {{ data.position }}.
    - id: arm_home
      trigger:
        kind: outcome
        function: home_gripper_picker_65
        outcome: finished
      text: The arm is home.
    interlocks:
    - id: arm_moving
      text: the arm is moving
      blocks:
      - lift_board
      - robot_arm_65_place
      - home_gripper_picker_65
      on_calls:
      - lift_board
      - robot_arm_65_place
      - home_gripper_picker_65
      until:
      - picked
      - pick_failed
      - placed
      - place_failed
      - arm_home
      timeout_s: 30
    expected_reactions:
      power_lost: flag_issue('power lost')
      stalled: flag_issue('no progress')
      grip_stuck: flag_issue('grip stop stuck')
      storage_full: flag_issue('magazine full')
      pick_failed: flag_issue('arm pick error')
      place_failed: flag_issue('arm place error')
    sop:
    - name: packing_bay
      title: One board through the Packing Bay
      done:
      - arm_home
      steps:
      - when: at_grip
        do: next_open_magazine()
        text: When B21 sees a board at the grip stop, find a free place on magazine.
      - when: place_free
        do: lift_board('pick_point')
        text: When a free place is known, let the arm pick the board at the pick_point.
      - when: picked
        do: robot_arm_65_place('{{ memory.place_free.position }}')
        text: When the arm holds the board, set it onto the free place.
      - when: placed
        do: home_gripper_picker_65()
        text: When the board is on its place, move the arm home.
planning_examples:
- order: process and stack two boards of radio module
  tasks:
  - module: finishing_lane
    task: process one board of 'radio module'
  - module: packing_bay
    task: stack the board onto the magazine
  - module: finishing_lane
    task: process one board of 'radio module'
  - module: packing_bay
    task: stack the board onto the magazine
agents:
  finishing_lane_operator:
    role: operator
    module: finishing_lane
    model: default
    history: 50
  packing_bay_operator:
    role: operator
    module: packing_bay
    model: default
    history: 50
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
