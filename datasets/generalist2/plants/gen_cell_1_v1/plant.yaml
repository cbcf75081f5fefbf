# Plant variant gen_cell_1_v1 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_cell_1_v1
  description: A generated plant of family 'cell' (seed 1) that handles crates.
  clock_start: '13:45:00'
  prompts: ../../../../prompts
  manager_scope: Line Office
models:
  default: local/gemma3-270m
objects:
  crate:
    id_prefix: crate
    shape: box
modules:
  treatment_bay:
    name: Treatment Bay
    role: responsible for taking one crate at a time through its stations to the pick cell
    capabilities:
    - process one crate of '<product>'
    origin:
    - 0.0
    - 0.0
    component_intro: 'The Treatment Bay has these parts:'
    components:
    - kind: conveyor
      id: K21
      start:
      - 0.0
      - 0.0
      end:
      - 1.15
      - 0.0
      speed: 0.15
      description: The main belt K21 runs all the time and carries the crates past the stops.
      feeds: stacking_cell.K22
    - kind: holder
      id: HD24
      conveyor: K21
      at: 0.15
      release_time: 2.0
      description: The infeed stop HD24 holds each crate until it is opened.
    - kind: proximity_sensor
      id: prox_1
      conveyor: K21
      at: 0.15
      description: prox_1 sees a crate at the infeed stop.
    - kind: holder
      id: HD23
      conveyor: K21
      at: 0.5
      release_time: 2.5
      description: The tag stop HD23 holds each crate until it is opened.
    - kind: proximity_sensor
      id: prox_4
      conveyor: K21
      at: 0.5
      description: prox_4 sees a crate at the tag stop.
    - kind: process_machine
      id: tag_printer_59
      process: tagging
      holder: HD23
      position:
      - 0.5
      - -0.15
      duration: 2.0
      description: The tag printer (tagging) works on the crate at HD23.
    - kind: holder
      id: HD21
      conveyor: K21
      at: 0.85
      release_time: 1.5
      description: The wrap stop HD21 holds each crate until it is opened.
    - kind: proximity_sensor
      id: prox_3
      conveyor: K21
      at: 0.85
      description: prox_3 sees a crate at the wrap stop.
    - kind: process_machine
      id: wrapper_62
      process: wrapping
      holder: HD21
      position:
      - 0.85
      - -0.15
      duration: 5.0
      description: The wrapper (wrapping) works on the crate at HD21.
    - kind: proximity_sensor
      id: prox_5
      conveyor: K21
      at: 1.1
      description: prox_5 sees a crate at the exit.
    functions:
    - name: raise_alarm
      description: Tell a person about a problem that needs help.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - raise_alarm('belt jammed')
      effect:
        type: alert
    - name: kill_motion
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: standby
      description: 'Do nothing for now: wait for the next event.'
      effect:
        type: no_action
    - name: open_stop_f
      description: Open the infeed stop for 2 seconds to let the crate go on.
      effect:
        type: holder_release
        component: HD24
    - name: open_stop_g
      description: Open the tag stop for 2.5 seconds to let the crate go on.
      effect:
        type: holder_release
        component: HD23
    - name: start_label_printer_59
      description: Let the tag printer tag the crate at HD23.
      params:
      - name: zone
        type: string
        description: Delivery zone printed on the tag.
        enum:
        - north
        - south
        - east
        - west
      examples:
      - start_label_printer_59('north')
      effect:
        type: machine_run
        component: tag_printer_59
      stamps:
      - result: tagging
        params:
        - zone
    - name: label_printer_59_verify_crate
      description: Verify that the crate at HD23 may be processed by the tag printer.
      effect:
        type: machine_check
        component: tag_printer_59
    - name: label_printer_59_status
      description: Report whether the tag printer is ready.
      effect:
        type: machine_status
        component: tag_printer_59
    - name: release_stop_h
      description: Open the wrap stop for 1.5 seconds to let the crate go on.
      effect:
        type: holder_release
        component: HD21
    - name: start_wrapper_62
      description: Let the wrapper wrap the crate at HD21.
      params:
      - name: turns
        type: int
        description: Turns of stretch film.
        min: 2
        max: 8
        typical:
        - 4
      examples:
      - start_wrapper_62(4)
      effect:
        type: machine_run
        component: wrapper_62
      stamps:
      - result: wrapping
        params:
        - turns
    - name: wrapper_62_verify_crate
      description: Verify that the crate at HD21 may be processed by the wrapper.
      effect:
        type: machine_check
        component: wrapper_62
    - name: wrapper_62_status
      description: Report whether the wrapper is ready.
      effect:
        type: machine_status
        component: wrapper_62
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
      text: '{{ module }} issues {{ call }}.'
      source: Operator
    - id: alerted
      trigger:
        kind: outcome
        function: raise_alarm
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: kill_motion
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
    - id: infeed_open
      trigger:
        kind: outcome
        component: HD24
        outcome: released
      text: HD24 has opened.
    - id: infeed_stuck
      trigger:
        kind: outcome
        component: HD24
        outcome: failed
      text: HD24 fails to open.
    - id: at_infeed
      trigger:
        kind: rising
        component: prox_1
      text: prox_1 detects a {{ object }} at the infeed stop.
    - id: tag_open
      trigger:
        kind: outcome
        component: HD23
        outcome: released
      text: HD23 is open.
    - id: tag_stuck
      trigger:
        kind: outcome
        component: HD23
        outcome: failed
      text: HD23 fails to open.
    - id: at_tag
      trigger:
        kind: rising
        component: prox_4
      text: prox_4 detects a {{ object }} at the tag stop.
    - id: tag_started
      trigger:
        kind: outcome
        function: start_label_printer_59
        outcome: started
      text: The tag printer starts ({{ data.zone }}).
    - id: tag_done
      trigger:
        kind: outcome
        function: start_label_printer_59
        outcome: finished
      text: The tag printer is done.
    - id: tag_failed
      trigger:
        kind: outcome
        function: start_label_printer_59
        outcome: failed
      text: The tag printer failed.
    - id: tag_verified
      trigger:
        kind: outcome
        function: label_printer_59_verify_crate
        outcome: verified
      text: The crate is verified for the tag printer.
    - id: tag_not_verified
      trigger:
        kind: outcome
        function: label_printer_59_verify_crate
        outcome: not_verified
      text: The crate may not be processed by the tag printer.
    - id: tag_ready
      trigger:
        kind: outcome
        function: label_printer_59_status
        outcome: ready
      text: The tag printer is ready.
    - id: tag_not_ready
      trigger:
        kind: outcome
        function: label_printer_59_status
        outcome: not_ready
      text: The tag printer is not ready.
    - id: wrap_open
      trigger:
        kind: outcome
        component: HD21
        outcome: released
      text: HD21 has opened.
    - id: wrap_stuck
      trigger:
        kind: outcome
        component: HD21
        outcome: failed
      text: HD21 does not open.
    - id: at_wrap
      trigger:
        kind: rising
        component: prox_3
      text: prox_3 sees a {{ object }} at the wrap stop.
    - id: wrap_started
      trigger:
        kind: outcome
        function: start_wrapper_62
        outcome: started
      text: The wrapper starts ({{ data.turns }}).
    - id: wrap_done
      trigger:
        kind: outcome
        function: start_wrapper_62
        outcome: finished
      text: The wrapper is done.
    - id: wrap_failed
      trigger:
        kind: outcome
        function: start_wrapper_62
        outcome: failed
      text: The wrapper failed.
    - id: wrap_verified
      trigger:
        kind: outcome
        function: wrapper_62_verify_crate
        outcome: verified
      text: The crate is verified for the wrapper.
    - id: wrap_not_verified
      trigger:
        kind: outcome
        function: wrapper_62_verify_crate
        outcome: not_verified
      text: The crate may not be processed by the wrapper.
    - id: wrap_ready
      trigger:
        kind: outcome
        function: wrapper_62_status
        outcome: ready
      text: The wrapper is ready.
    - id: wrap_not_ready
      trigger:
        kind: outcome
        function: wrapper_62_status
        outcome: not_ready
      text: The wrapper is not ready.
    - id: at_exit
      trigger:
        kind: rising
        component: prox_5
      text: prox_5 reports a {{ object }} at the exit.
    expected_reactions:
      power_lost: raise_alarm('power lost')
      stalled: raise_alarm('no progress')
      infeed_stuck: raise_alarm('infeed stop stuck')
      tag_stuck: raise_alarm('tag stop stuck')
      tag_failed: raise_alarm('tag printer failure')
      tag_not_verified: raise_alarm('crate not verified')
      tag_not_ready: raise_alarm('tag printer not ready')
      wrap_stuck: raise_alarm('wrap stop stuck')
      wrap_failed: raise_alarm('wrapper failure')
      wrap_not_verified: raise_alarm('crate not verified')
      wrap_not_ready: raise_alarm('wrapper not ready')
    sop:
    - name: treatment_bay
      title: One crate through the Treatment Bay
      done:
      - at_exit
      steps:
      - when: at_infeed
        do: open_stop_f()
        text: When prox_1 sees a crate at the infeed stop, open HD24 to let it in.
      - when: at_tag
        do: label_printer_59_verify_crate()
        text: If prox_4 sees the crate at the tag stop, verify that it may be processed.
      - when: tag_verified
        do: label_printer_59_status()
        text: Once the crate is verified, check the status of the tag printer.
      - when: tag_ready
        do: start_label_printer_59('west')
        text: Once the tag printer is ready, tag it for zone west.
      - when: tag_done
        do: open_stop_g()
        text: When the tag printer is done, open HD23.
      - when: at_wrap
        do: wrapper_62_verify_crate()
        text: Once prox_3 sees the crate at the wrap stop, verify that it may be processed.
      - when: wrap_verified
        do: wrapper_62_status()
        text: As soon as the crate is verified, check the status of the wrapper.
      - when: wrap_ready
        do: start_wrapper_62(2)
        text: If the wrapper is ready, wrap it with 2 turns of film.
      - when: wrap_done
        do: release_stop_h()
        text: When the wrapper is done, open HD21.
  stacking_cell:
    name: Stacking Unit
    role: responsible for setting every crate that reaches its pick stop onto a free place of the pallet
    capabilities:
    - stack the crate onto the pallet
    origin:
    - 1.2
    - 0.0
    task_start: with_previous
    component_intro: 'The Stacking Unit has these parts:'
    components:
    - kind: conveyor
      id: K22
      start:
      - 0.0
      - 0.0
      end:
      - 0.5
      - 0.0
      speed: 0.15
      description: The pick belt K22 brings the crates from the Treatment Bay to the pick stop.
    - kind: holder
      id: stop_j
      conveyor: K22
      at: 0.35
      release_time: 1.5
      description: The take-off stop stop_j holds each crate until it is opened.
    - kind: proximity_sensor
      id: prox_2
      conveyor: K22
      at: 0.35
      description: prox_2 sees a crate at the take-off stop.
    - kind: shelf_storage
      id: pallet_66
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
      pitch: 0.08
      description: The pallet pallet_66 has 4 places, R_20 to R_23.
    - kind: robot_arm
      id: picker_67
      base:
      - 0.35
      - 0.16
      storage: pallet_66
      positions:
        pick_point:
          holder: stop_j
      pick_time: 2.0
      place_time: 1.5
      reset_time: 1.5
      description: The arm picker_67 picks the crate at the pick point and sets it onto a place of pallet_66.
    functions:
    - name: raise_alarm
      description: Ask a human for help with a problem.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - raise_alarm('belt jammed')
      effect:
        type: alert
    - name: kill_motion
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: standby
      description: Nothing to do now (an object is on its way, a machine is busy).
      effect:
        type: no_action
    - name: release_stop_j
      description: Open the take-off stop for 1.5 seconds to let the crate go on.
      effect:
        type: holder_release
        component: stop_j
    - name: query_pallet
      description: Find a free place on pallet_66.
      effect:
        type: query_free_shelf
        component: pallet_66
    - name: take_crate
      description: Let the arm pick the crate at a position.
      params:
      - name: position
        type: string
        enum:
        - pick_point
        - R_20
        - R_21
        - R_22
        - R_23
        description: '''pick_point'' or a place such as ''R_20''.'
      examples:
      - take_crate('pick_point')
      effect:
        type: arm_pick
        component: picker_67
    - name: picker_67_set
      description: Let the arm set the crate it holds onto a position.
      params:
      - name: position
        type: string
        enum:
        - pick_point
        - R_20
        - R_21
        - R_22
        - R_23
        description: '''pick_point'' or a place such as ''R_20''.'
      examples:
      - picker_67_set('R_23')
      effect:
        type: arm_place
        component: picker_67
    - name: retract_picker_67
      description: Move the arm back to its home pose.
      effect:
        type: arm_reset
        component: picker_67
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
      text: '{{ module }} issues {{ call }}.'
      source: Operator
    - id: alerted
      trigger:
        kind: outcome
        function: raise_alarm
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: kill_motion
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
    - id: take_off_open
      trigger:
        kind: outcome
        component: stop_j
        outcome: released
      text: stop_j is released.
    - id: take_off_stuck
      trigger:
        kind: outcome
        component: stop_j
        outcome: failed
      text: stop_j does not open.
    - id: at_take_off
      trigger:
        kind: rising
        component: prox_2
      text: prox_2 sees a {{ object }} at the take-off stop.
    - id: place_free
      trigger:
        kind: outcome
        function: query_pallet
        outcome: found
      text: Place {{ data.position }} of pallet_66 is free.
    - id: storage_full
      trigger:
        kind: outcome
        function: query_pallet
        outcome: none
      text: pallet_66 is full.
    - id: picked
      trigger:
        kind: outcome
        function: take_crate
        outcome: finished
      text: The arm holds the crate from {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: take_crate
        outcome: failed
      text: The arm could not pick at {{ data.position }}.
    - id: placed
      trigger:
        kind: outcome
        function: picker_67_set
        outcome: finished
      text: The crate is on place {{ data.position }}.
    - id: place_failed
      trigger:
        kind: outcome
        function: picker_67_set
        outcome: failed
      text: The arm could not place at {{ data.position }}.
    - id: arm_home
      trigger:
        kind: outcome
        function: retract_picker_67
        outcome: finished
      text: The arm is home.
    interlocks:
    - id: arm_moving
      text: the arm is moving
      blocks:
      - take_crate
      - picker_67_set
      - retract_picker_67
      on_calls:
      - take_crate
      - picker_67_set
      - retract_picker_67
      until:
      - picked
      - pick_failed
      - placed
      - place_failed
      - arm_home
      timeout_s: 30
    expected_reactions:
      power_lost: raise_alarm('power lost')
      stalled: raise_alarm('no progress')
      take_off_stuck: raise_alarm('take-off stop stuck')
      storage_full: raise_alarm('pallet full')
      pick_failed: raise_alarm('arm pick error')
      place_failed: raise_alarm('arm place error')
    sop:
    - name: stacking_cell
      title: One crate through the Stacking Unit
      done:
      - arm_home
      steps:
      - when: at_take_off
        do: query_pallet()
        text: Once prox_2 sees a crate at the take-off stop, find a free place on pallet_66.
      - when: place_free
        do: take_crate('pick_point')
        text: When a free place is known, let the arm pick the crate at the pick_point.
      - when: picked
        do: picker_67_set('{{ memory.place_free.position }}')
        text: As soon as the arm holds the crate, place it onto the free place.
      - when: placed
        do: retract_picker_67()
        text: When the crate is on its place, move the arm home.
planning_examples:
- order: process and stack two crates of carrots
  tasks:
  - module: treatment_bay
    task: process one crate of 'carrots'
  - module: stacking_cell
    task: stack the crate onto the pallet
  - module: treatment_bay
    task: process one crate of 'carrots'
  - module: stacking_cell
    task: stack the crate onto the pallet
agents:
  treatment_bay_operator:
    role: operator
    module: treatment_bay
    model: default
    history: 58
  stacking_cell_operator:
    role: operator
    module: stacking_cell
    model: default
    history: 58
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
