# Plant variant gen_cell_4_v504 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_cell_4_v504
  description: A generated plant of family 'cell' (seed 4) that handles boards.
  clock_start: '22:00:00'
  prompts: ../../../../prompts
  manager_scope: Shift Desk
models:
  default: local/gemma3-270m
objects:
  board:
    id_prefix: board
    shape: box
modules:
  treatment_row:
    name: Treatment Row
    role: responsible for taking one board at a time through its stations to the pick cell
    capabilities:
    - process one board of '<product>'
    origin:
    - 0.0
    - 0.0
    component_intro: 'The Treatment Row has these parts:'
    components:
    - kind: conveyor
      id: B22
      start:
      - 0.0
      - 0.0
      end:
      - 0.95
      - 0.0
      speed: 0.15
      description: The main belt B22 runs all the time and carries the boards past the stops.
      feeds: loading_row.B20
    - kind: holder
      id: Q24
      conveyor: B22
      at: 0.15
      release_time: 1.5
      description: The intake stop Q24 holds each board until it is opened.
    - kind: proximity_sensor
      id: EY20
      conveyor: B22
      at: 0.15
      description: EY20 sees a board at the intake stop.
    - kind: holder
      id: Q27
      conveyor: B22
      at: 0.4
      release_time: 2.5
      description: The coat stop Q27 holds each board until it is opened.
    - kind: proximity_sensor
      id: EY21
      conveyor: B22
      at: 0.4
      description: EY21 sees a board at the coat stop.
    - kind: process_machine
      id: coater_28
      process: coating
      holder: Q27
      position:
      - 0.4
      - 0.15
      duration: 5.0
      description: The coater (coating) works on the board at Q27.
    - kind: holder
      id: Q29
      conveyor: B22
      at: 0.65
      release_time: 1.5
      description: The flash stop Q29 holds each board until it is opened.
    - kind: proximity_sensor
      id: EY22
      conveyor: B22
      at: 0.65
      description: EY22 sees a board at the flash stop.
    - kind: process_machine
      id: flasher_30
      process: flashing
      holder: Q29
      position:
      - 0.65
      - 0.15
      duration: 5.0
      description: The flasher (flashing) works on the board at Q29.
    - kind: proximity_sensor
      id: EY23
      conveyor: B22
      at: 0.9
      description: EY23 sees a board at the exit.
    functions:
    - name: page_technician
      description: Ask a human for help with a problem.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - page_technician('belt jammed')
      effect:
        type: alert
    - name: halt_all
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: nothing_to_do
      description: Nothing to do now (an object is on its way, a machine is busy).
      effect:
        type: no_action
    - name: lower_Q24
      description: Open the intake stop for 1.5 seconds to let the board go on.
      effect:
        type: holder_release
        component: Q24
    - name: lower_Q27
      description: Open the coat stop for 2.5 seconds to let the board go on.
      effect:
        type: holder_release
        component: Q27
    - name: start_coater_28
      description: Let the coater coat the board at Q27.
      params:
      - name: layers
        type: int
        description: Number of coating layers.
        min: 1
        max: 4
        typical:
        - 4
      examples:
      - start_coater_28(4)
      effect:
        type: machine_run
        component: coater_28
      stamps:
      - result: coating
        params:
        - layers
    - name: lower_Q29
      description: Open the flash stop for 1.5 seconds to let the board go on.
      effect:
        type: holder_release
        component: Q29
    - name: start_flasher_30
      description: Let the flasher flash the board at Q29.
      params:
      - name: firmware
        type: string
        description: Firmware release to write.
        enum:
        - v2
        - v3
        - v4
        - v5
      examples:
      - start_flasher_30('v2')
      effect:
        type: machine_run
        component: flasher_30
      stamps:
      - result: flashing
        params:
        - firmware
    - name: flasher_30_verify_board
      description: Verify that the board at Q29 may be processed by the flasher.
      effect:
        type: machine_check
        component: flasher_30
    - name: flasher_30_status
      description: Report whether the flasher is ready.
      effect:
        type: machine_status
        component: flasher_30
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
      text: '{{ module }} calls {{ call }}.'
      source: Operator
    - id: alerted
      trigger:
        kind: outcome
        function: page_technician
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: halt_all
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
        component: Q24
        outcome: released
      text: Q24 is open.
    - id: intake_stuck
      trigger:
        kind: outcome
        component: Q24
        outcome: failed
      text: Q24 does not open.
    - id: at_intake
      trigger:
        kind: rising
        component: EY20
      text: A {{ object }} reaches the intake stop (EY20).
    - id: coat_open
      trigger:
        kind: outcome
        component: Q27
        outcome: released
      text: Q27 is open.
    - id: coat_stuck
      trigger:
        kind: outcome
        component: Q27
        outcome: failed
      text: Q27 does not open.
    - id: at_coat
      trigger:
        kind: rising
        component: EY21
      text: A {{ object }} reaches the coat stop (EY21).
    - id: coat_started
      trigger:
        kind: outcome
        function: start_coater_28
        outcome: started
      text: The coater starts ({{ data.layers }}).
    - id: coat_done
      trigger:
        kind: outcome
        function: start_coater_28
        outcome: finished
      text: The coater is done.
    - id: coat_failed
      trigger:
        kind: outcome
        function: start_coater_28
        outcome: failed
      text: The coater failed.
    - id: flash_open
      trigger:
        kind: outcome
        component: Q29
        outcome: released
      text: Q29 is open.
    - id: flash_stuck
      trigger:
        kind: outcome
        component: Q29
        outcome: failed
      text: Q29 does not open.
    - id: at_flash
      trigger:
        kind: rising
        component: EY22
      text: A {{ object }} reaches the flash stop (EY22).
    - id: flash_started
      trigger:
        kind: outcome
        function: start_flasher_30
        outcome: started
      text: The flasher starts ({{ data.firmware }}).
    - id: flash_done
      trigger:
        kind: outcome
        function: start_flasher_30
        outcome: finished
      text: The flasher is done.
    - id: flash_failed
      trigger:
        kind: outcome
        function: start_flasher_30
        outcome: failed
      text: The flasher failed.
    - id: flash_verified
      trigger:
        kind: outcome
        function: flasher_30_verify_board
        outcome: verified
      text: The board is verified for the flasher.
    - id: flash_not_verified
      trigger:
        kind: outcome
        function: flasher_30_verify_board
        outcome: not_verified
      text: The board may not be processed by the flasher.
    - id: flash_ready
      trigger:
        kind: outcome
        function: flasher_30_status
        outcome: ready
      text: The flasher is ready.
    - id: flash_not_ready
      trigger:
        kind: outcome
        function: flasher_30_status
        outcome: not_ready
      text: The flasher is not ready.
    - id: at_exit
      trigger:
        kind: rising
        component: EY23
      text: A {{ object }} reaches the exit (EY23).
    expected_reactions:
      power_lost: page_technician('power lost')
      stalled: page_technician('no progress')
      intake_stuck: page_technician('intake stop stuck')
      coat_stuck: page_technician('coat stop stuck')
      coat_failed: page_technician('coater failure')
      flash_stuck: page_technician('flash stop stuck')
      flash_failed: page_technician('flasher failure')
      flash_not_verified: page_technician('board not verified')
      flash_not_ready: page_technician('flasher not ready')
    sop:
    - name: treatment_row
      title: One board through the Treatment Row
      done:
      - at_exit
      steps:
      - when: at_intake
        do: lower_Q24()
        text: When EY20 sees a board at the intake stop, open Q24 to let it in.
      - when: at_coat
        do: start_coater_28(3)
        text: When EY21 sees the board at the coat stop, coat it with 3 layers.
      - when: coat_done
        do: lower_Q27()
        text: When the coater is done, open Q27.
      - when: at_flash
        do: flasher_30_status()
        text: When EY22 sees the board at the flash stop, check the status of the flasher.
      - when: flash_ready
        do: flasher_30_verify_board()
        text: When the flasher is ready, verify that it may be processed.
      - when: flash_verified
        do: start_flasher_30('v4')
        text: When the board is verified, flash it with firmware v4.
      - when: flash_done
        do: lower_Q29()
        text: When the flasher is done, open Q29.
  loading_row:
    name: Loading Row
    role: responsible for setting every board that reaches its pick stop onto a free place of the tray
    capabilities:
    - stack the board onto the tray
    origin:
    - 1.0
    - 0.0
    task_start: with_previous
    component_intro: 'The Loading Row has these parts:'
    components:
    - kind: conveyor
      id: B20
      start:
      - 0.0
      - 0.0
      end:
      - 0.5
      - 0.0
      speed: 0.15
      description: The pick belt B20 brings the boards from the Treatment Row to the pick stop.
    - kind: holder
      id: Q32
      conveyor: B20
      at: 0.35
      release_time: 2.0
      description: The pick stop Q32 holds each board until it is opened.
    - kind: proximity_sensor
      id: EY24
      conveyor: B20
      at: 0.35
      description: EY24 sees a board at the pick stop.
    - kind: shelf_storage
      id: tray
      origin:
      - 0.15
      - 0.33
      rows:
      - R
      columns:
      - 20
      - 21
      - 22
      - 23
      - 24
      pitch: 0.08
      description: The tray tray has 5 places, R_20 to R_24.
    - kind: robot_arm
      id: arm_33
      base:
      - 0.35
      - 0.16
      storage: tray
      positions:
        handover:
          holder: Q32
      pick_time: 1.5
      place_time: 1.0
      reset_time: 1.5
      description: The arm arm_33 picks the board at the handover and sets it onto a place of tray.
    functions:
    - name: page_technician
      description: Tell a person about a problem that needs help.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - page_technician('belt jammed')
      effect:
        type: alert
    - name: halt_all
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: nothing_to_do
      description: 'Do nothing for now: wait for the next event.'
      effect:
        type: no_action
    - name: lower_Q32
      description: Open the pick stop for 2 seconds to let the board go on.
      effect:
        type: holder_release
        component: Q32
    - name: free_place_tray
      description: Find a free place on tray.
      effect:
        type: query_free_shelf
        component: tray
    - name: arm_33_pick
      description: Let the arm pick the board at a position.
      params:
      - name: position
        type: string
        enum:
        - handover
        - R_20
        - R_21
        - R_22
        - R_23
        - R_24
        description: '''handover'' or a place such as ''R_20''.'
      examples:
      - arm_33_pick('handover')
      effect:
        type: arm_pick
        component: arm_33
    - name: set_down_board
      description: Let the arm set the board it holds onto a position.
      params:
      - name: position
        type: string
        enum:
        - handover
        - R_20
        - R_21
        - R_22
        - R_23
        - R_24
        description: '''handover'' or a place such as ''R_20''.'
      examples:
      - set_down_board('R_24')
      effect:
        type: arm_place
        component: arm_33
    - name: retract_arm_33
      description: Move the arm back to its home pose.
      effect:
        type: arm_reset
        component: arm_33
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
        function: page_technician
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: halt_all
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
    - id: pick_open
      trigger:
        kind: outcome
        component: Q32
        outcome: released
      text: Q32 is open.
    - id: pick_stuck
      trigger:
        kind: outcome
        component: Q32
        outcome: failed
      text: Q32 does not open.
    - id: at_pick
      trigger:
        kind: rising
        component: EY24
      text: A {{ object }} reaches the pick stop (EY24).
    - id: place_free
      trigger:
        kind: outcome
        function: free_place_tray
        outcome: found
      text: Place {{ data.position }} of tray is free.
    - id: storage_full
      trigger:
        kind: outcome
        function: free_place_tray
        outcome: none
      text: tray is full.
    - id: picked
      trigger:
        kind: outcome
        function: arm_33_pick
        outcome: finished
      text: The arm holds the board from {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: arm_33_pick
        outcome: failed
      text: The arm could not pick at {{ data.position }}.
    - id: placed
      trigger:
        kind: outcome
        function: set_down_board
        outcome: finished
      text: The board is on place {{ data.position }}.
    - id: place_failed
      trigger:
        kind: outcome
        function: set_down_board
        outcome: failed
      text: The arm could not place at {{ data.position }}.
    - id: arm_home
      trigger:
        kind: outcome
        function: retract_arm_33
        outcome: finished
      text: The arm is home.
    interlocks:
    - id: arm_moving
      text: the arm is moving
      blocks:
      - arm_33_pick
      - set_down_board
      - retract_arm_33
      on_calls:
      - arm_33_pick
      - set_down_board
      - retract_arm_33
      until:
      - picked
      - pick_failed
      - placed
      - place_failed
      - arm_home
      timeout_s: 30
    expected_reactions:
      power_lost: page_technician('power lost')
      stalled: page_technician('no progress')
      pick_stuck: page_technician('pick stop stuck')
      storage_full: page_technician('tray full')
      pick_failed: page_technician('arm pick error')
      place_failed: page_technician('arm place error')
    sop:
    - name: loading_row
      title: One board through the Loading Row
      done:
      - arm_home
      steps:
      - when: at_pick
        do: free_place_tray()
        text: When EY24 sees a board at the pick stop, find a free place on tray.
      - when: place_free
        do: arm_33_pick('handover')
        text: When a free place is known, let the arm pick the board at the handover.
      - when: picked
        do: set_down_board('{{ memory.place_free.position }}')
        text: When the arm holds the board, set it onto the free place.
      - when: placed
        do: retract_arm_33()
        text: When the board is on its place, move the arm home.
planning_examples:
- order: process and stack two boards of controller board
  tasks:
  - module: treatment_row
    task: process one board of 'controller board'
  - module: loading_row
    task: stack the board onto the tray
  - module: treatment_row
    task: process one board of 'controller board'
  - module: loading_row
    task: stack the board onto the tray
agents:
  treatment_row_operator:
    role: operator
    module: treatment_row
    model: default
    history: 50
  loading_row_operator:
    role: operator
    module: loading_row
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
