# Plant variant lab_v2 (shopfloor plant mutate); edits in variant.json.
plant:
  name: lab_v2
  description: 'A modular lab production system: an MES that assigns tasks, four stations sharing one transfer-line layout
    (Storage, Inspection, CNC, Painting) and a mobile transport robot.'
  clock_start: '12:04:00'
  prompts: ../../../../prompts
  manager_scope: MES
models:
  default: local/gemma3-270m
  operator: local/gemma3-270m+lab4
  manager: local/gemma3-270m+mes
fragments:
  common:
    description: Task handling, alerts and generic faults shared by every module.
    placement: after
    functions:
    - name: call_operator
      description: This function is used within automation systems to notify a human supervisor about specific issues or events
        that require attention.
      params:
      - name: reason
        type: string
        free_text: true
        description: Provides detailed information about specific issues.
      examples:
      - call_operator('Holder stop_2 failure')
      effect:
        type: alert
    - name: e_stop
      description: This function is used to halt all machine activity in an emergency.
      effect:
        type: emergency_stop
    - name: no_action
      description: Call this when the latest events need no reaction from you (for example while a conveyor is still running
        or a process is still going on).
      effect:
        type: no_action
    events:
    - id: task_assigned_mes
      trigger:
        kind: task_assigned
      text: 'Task assigned to {{ module }}: {{ task }}.'
      source: Manager
      level: planning
      scopes:
      - MES
    - id: task_assigned
      trigger:
        kind: task_assigned
      text: 'task assigned: {{ task }}.'
      source: Manager
      level: planning
    - id: task_received
      trigger:
        kind: task_received
      text: 'task received: {{ task }}.'
      level: planning
    - id: call
      trigger:
        kind: call
      text: '{{ module }} calls function: {{ call }}.'
      source: Operator
    - id: alert_sent
      trigger:
        kind: outcome
        function: call_operator
        outcome: sent
      text: 'The supervisor is alerted: {{ data.reason }}.'
      source: Operator
    - id: emergency_stopped
      trigger:
        kind: outcome
        function: e_stop
        outcome: stopped
      text: 'Emergency stop: all activity of {{ module }} is halted.'
      source: Operator
    - id: electrical_failure
      trigger:
        kind: fault
        fault: electrical
      text: Electrical failure.
    - id: inactivity_timeout
      trigger:
        kind: timeout
        after: 120
      text: Inactivity timeout.
    expected_reactions:
      electrical_failure: call_operator('Electrical failure of the module')
      inactivity_timeout: call_operator('Inactivity timeout, no progress')
  transfer_line:
    description: Four time-driven conveyors with holders stop_1-stop_3, switch S1 and sensors.
    components:
    - kind: conveyor
      id: CV4
      start:
      - 0.0
      - 0.0
      end:
      - 0.8
      - 0.0
      speed: 0.1
      feeds: CV3
      description: Conveyor CV4 runs from the station's infeed to the processing point at Holder stop_2 in between and connects
        to Conveyor CV3 at the other end.
    - kind: conveyor
      id: CV3
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      description: Conveyor CV3 connects to Conveyor CV4 at one end. Conveyor CV3 connects to an export verification point
        at Holder stop_1 in between, to Conveyor CV1 through Switch S1 and to Conveyor CV2 in between.
    - kind: conveyor
      id: CV2
      start:
      - 1.0
      - 0.45
      end:
      - 1.0
      - 0.05
      speed: 0.1
      feeds: CV3
      feeds_at: 0.15
      description: Conveyor CV2 connects to the entrance of the station, where the transport robot unloads, at one end. Conveyor
        CV2 connects to Conveyor CV3 at the other end.
    - kind: conveyor
      id: CV1
      start:
      - 1.35
      - -0.05
      end:
      - 1.35
      - -0.45
      speed: 0.1
      description: Conveyor CV1 connects to Conveyor CV3 at one end and to the exit of the station, where the transport robot
        loads, at the other end.
    - kind: proximity_sensor
      id: BG56
      conveyor: CV4
      at: 0.03
      description: BG56 is a proximity sensor located at the infeed end of the Conveyor CV4; it can detect the presence of
        a workpiece or a carrier.
    - kind: proximity_sensor
      id: S10
      conveyor: CV4
      at: 0.4
      description: S10 is a proximity sensor located in the middle of the Conveyor CV4 at the Holder stop_2; it can detect
        the presence of a workpiece or a carrier.
    - kind: rfid_reader
      id: ID1
      conveyor: CV4
      at: 0.4
      description: ID1 is an RFID sensor located in the middle of the Conveyor CV4 at Holder stop_2; it can read the workpiece
        information.
    - kind: proximity_sensor
      id: S20
      conveyor: CV4
      at: 0.77
      description: S20 is a proximity sensor located at the outlet end of the Conveyor CV4; it can detect the presence of
        a workpiece.
    - kind: proximity_sensor
      id: S30
      conveyor: CV3
      at: 0.03
      description: S30 is a proximity sensor located at the infeed end of the Conveyor CV3; it can detect the presence of
        a workpiece.
    - kind: proximity_sensor
      id: S40
      conveyor: CV3
      at: 0.4
      description: S40 is a proximity sensor located in the middle of the Conveyor CV3; it can detect the presence of a workpiece
        before Holder stop_1 of the export verification point.
    - kind: proximity_sensor
      id: S70
      conveyor: CV3
      at: 0.87
      description: S70 is a proximity sensor located at the outlet end of the Conveyor CV3; it can detect the presence of
        a workpiece.
    - kind: proximity_sensor
      id: S60
      conveyor: CV2
      at: 0.3
      description: S60 is a proximity sensor located in the middle of the Conveyor CV2; it can detect the presence of a workpiece
        before Holder stop_3.
    - kind: proximity_sensor
      id: S50
      conveyor: CV1
      at: 0.2
      description: S50 is a proximity sensor located in the middle of the Conveyor CV1; it can detect the presence of a workpiece.
    - kind: holder
      id: stop_1
      conveyor: CV3
      at: 0.4
      release_time: 3.0
      description: stop_1 is a holder located in the middle of the Conveyor CV3; Holder stop_1 can hold the workpiece in position,
        preparing it for export. Holder stop_1 is normally at holding position.
    - kind: holder
      id: stop_2
      conveyor: CV4
      at: 0.4
      release_time: 3.0
      description: stop_2 is a holder located in the middle of the Conveyor CV4; Holder stop_2 can hold the workpiece in position,
        fixing it at the processing point. Holder stop_2 is normally at holding position.
    - kind: holder
      id: stop_3
      conveyor: CV2
      at: 0.3
      release_time: 3.0
      description: stop_3 is a holder located in the middle of the Conveyor CV2; Holder stop_3 can hold the workpiece in position.
        Holder stop_3 is normally at holding position.
    - kind: switch
      id: S1
      conveyor: CV3
      at: 0.5
      divert_to: CV1
      diverting:
      - reject
      passing:
      - straight
      description: S1 is a switch located in the middle of the Conveyor CV3 and after the Holder stop_1; Switch S1 can divert
        the workpiece path from Conveyor CV3 to Conveyor CV1 if actuated.
    functions:
    - name: move_line_1
      description: This function is used to start Conveyor CV4 and run it for a specified duration in a specified direction.
      params:
      - name: direction
        type: string
        enum:
        - forward
        - reverse
        description: Specifies the direction in which the conveyor should move.
      - name: time
        type: float
        min: 0.5
        max: 60
        typical:
        - 2
        - 8
        - 13
        description: Specifies the duration in seconds for which the conveyor should continue to run after being activated.
      examples:
      - move_line_1('forward', 13)
      - move_line_1('forward', 2)
      - move_line_1('reverse', 2)
      effect:
        type: conveyor_run
        component: CV4
    - name: move_line_2
      description: This function is used to start Conveyor CV3 and run it for a specified duration in a specified direction.
      params:
      - name: direction
        type: string
        enum:
        - forward
        - reverse
        description: Specifies the direction in which the conveyor should move.
      - name: time
        type: float
        min: 0.5
        max: 60
        typical:
        - 2
        - 8
        - 13
        description: Specifies the duration in seconds for which the conveyor should continue to run after being activated.
      examples:
      - move_line_2('forward', 13)
      - move_line_2('forward', 2)
      - move_line_2('reverse', 2)
      effect:
        type: conveyor_run
        component: CV3
    - name: move_line_3
      description: This function is used to start Conveyor CV2 and run it for a specified duration in a specified direction.
      params:
      - name: direction
        type: string
        enum:
        - forward
        - reverse
        description: Specifies the direction in which the conveyor should move.
      - name: time
        type: float
        min: 0.5
        max: 60
        typical:
        - 2
        - 8
        - 13
        description: Specifies the duration in seconds for which the conveyor should continue to run after being activated.
      examples:
      - move_line_3('forward', 8)
      - move_line_3('forward', 2)
      effect:
        type: conveyor_run
        component: CV2
    - name: move_line_4
      description: This function is used to start Conveyor CV1 and run it for a specified duration in a specified direction.
      params:
      - name: direction
        type: string
        enum:
        - forward
        - reverse
        description: Specifies the direction in which the conveyor should move.
      - name: time
        type: float
        min: 0.5
        max: 60
        typical:
        - 2
        - 8
        - 13
        description: Specifies the duration in seconds for which the conveyor should continue to run after being activated.
      examples:
      - move_line_4('forward', 8)
      effect:
        type: conveyor_run
        component: CV1
    - name: open_stop_1
      description: This function is used to disengage Holder stop_1 for 3 seconds, thereby releasing the workpiece held in
        position.
      effect:
        type: holder_release
        component: stop_1
    - name: open_stop_2
      description: This function is used to disengage Holder stop_2 for 3 seconds, thereby releasing the workpiece held in
        position.
      effect:
        type: holder_release
        component: stop_2
    - name: open_stop_3
      description: This function is used to disengage Holder stop_3 for 3 seconds, thereby releasing the workpiece held in
        position.
      effect:
        type: holder_release
        component: stop_3
    - name: set_switch
      description: This function commands a switch mechanism that determines whether the workpiece continues on its current
        path on Conveyor CV3 or is diverted to Conveyor CV1.
      params:
      - name: action
        type: string
        enum:
        - reject
        - straight
        description: '"reject" to redirect the workpiece to Conveyor CV1, or "straight" to allow it to remain on Conveyor
          CV3.'
      examples:
      - set_switch('reject')
      effect:
        type: switch_set
        component: S1
    events:
    - id: bg56_on
      trigger:
        kind: rising
        component: BG56
      text: BG56 sees a {{ object }} at the infeed of conveyor CV4.
    - id: bg56_off
      trigger:
        kind: falling
        component: BG56
      text: A {{ object }} passes BG56.
    - id: bg51_on
      trigger:
        kind: rising
        component: S10
      text: S10 detects a {{ object }} at the holder stop_2 on conveyor CV4.
    - id: bg51_off
      trigger:
        kind: falling
        component: S10
      text: A {{ object }} passes S10.
    - id: bg57_on
      trigger:
        kind: rising
        component: S20
      text: S20 reports a {{ object }} at the outlet of conveyor CV4.
    - id: bg57_off
      trigger:
        kind: falling
        component: S20
      text: A {{ object }} has passed S20.
    - id: bg26_on
      trigger:
        kind: rising
        component: S30
      text: S30 detects a {{ object }} at the infeed of the conveyor CV3.
    - id: bg26_off
      trigger:
        kind: falling
        component: S30
      text: A {{ object }} passes S30.
    - id: bg21_on
      trigger:
        kind: rising
        component: S40
      text: S40 sees a {{ object }} at the Holder stop_1 on conveyor CV3.
    - id: bg21_off
      trigger:
        kind: falling
        component: S40
      text: A {{ object }} passes S40.
    - id: bg27_on
      trigger:
        kind: rising
        component: S70
      text: S70 detects a {{ object }} at the outlet of the conveyor CV3.
    - id: bg27_off
      trigger:
        kind: falling
        component: S70
      text: A {{ object }} has passed S70.
    - id: bg41_on
      trigger:
        kind: rising
        component: S60
      text: S60 registers a {{ object }} at the holder stop_3.
    - id: bg41_off
      trigger:
        kind: falling
        component: S60
      text: A {{ object }} passes S60.
    - id: bg42_on
      trigger:
        kind: rising
        component: S50
      text: S50 detects a {{ object }} on conveyor CV1.
    - id: bg42_off
      trigger:
        kind: falling
        component: S50
      text: A {{ object }} passes S50.
    - id: c1_started
      trigger:
        kind: outcome
        component: CV4
        outcome: started
      source: Operator
      text: Conveyor CV4 starts running for {{ data.time }} seconds.
    - id: c2_started
      trigger:
        kind: outcome
        component: CV3
        outcome: started
      source: Operator
      text: Conveyor CV3 runs for {{ data.time }} seconds.
    - id: c3_started
      trigger:
        kind: outcome
        component: CV2
        outcome: started
      source: Operator
      text: Conveyor CV2 is running for {{ data.time }} seconds.
    - id: c4_started
      trigger:
        kind: outcome
        component: CV1
        outcome: started
      source: Operator
      text: Conveyor CV1 runs for {{ data.time }} seconds.
    - id: c1_failed
      trigger:
        kind: outcome
        component: CV4
        outcome: failed
      text: Conveyor CV4 fails to move {{ data.direction }}.
    - id: c2_failed
      trigger:
        kind: outcome
        component: CV3
        outcome: failed
      text: Conveyor CV3 fails to move {{ data.direction }}.
    - id: c3_failed
      trigger:
        kind: outcome
        component: CV2
        outcome: failed
      text: Conveyor CV2 cannot move {{ data.direction }}.
    - id: c4_failed
      trigger:
        kind: outcome
        component: CV1
        outcome: failed
      text: Conveyor CV1 does not move {{ data.direction }}.
    - id: h1_released
      trigger:
        kind: outcome
        component: stop_1
        outcome: released
      text: Holder stop_1 is open.
    - id: h1_raised
      trigger:
        kind: outcome
        component: stop_1
        outcome: raised
      text: Holder stop_1 is raised.
    - id: h1_failed
      trigger:
        kind: outcome
        component: stop_1
        outcome: failed
      text: Holder stop_1 fails to be released.
    - id: h2_released
      trigger:
        kind: outcome
        component: stop_2
        outcome: released
      text: Holder stop_2 is released.
    - id: h2_raised
      trigger:
        kind: outcome
        component: stop_2
        outcome: raised
      text: Holder stop_2 holds again.
    - id: h2_failed
      trigger:
        kind: outcome
        component: stop_2
        outcome: failed
      text: Holder stop_2 is stuck.
    - id: h3_released
      trigger:
        kind: outcome
        component: stop_3
        outcome: released
      text: Holder stop_3 has released.
    - id: h3_raised
      trigger:
        kind: outcome
        component: stop_3
        outcome: raised
      text: Holder stop_3 is raised.
    - id: h3_failed
      trigger:
        kind: outcome
        component: stop_3
        outcome: failed
      text: Holder stop_3 fails to be released.
    - id: s1_divert
      trigger:
        kind: outcome
        component: S1
        outcome: set
        where:
          action: reject
      text: Switch is set to divert the workpieces.
    - id: s1_continue
      trigger:
        kind: outcome
        component: S1
        outcome: set
        where:
          action: straight
      text: Switch is set to let the workpieces continue.
    - id: s1_failed
      trigger:
        kind: outcome
        component: S1
        outcome: failed
      text: Switch fails to divert.
    expected_reactions:
      c1_failed: call_operator('Conveyor CV4 does not move')
      c2_failed: call_operator('Conveyor CV3 is stuck')
      c3_failed: call_operator('Conveyor CV2 does not move')
      c4_failed: call_operator('Conveyor CV1 fails to move')
      h1_failed: call_operator('Holder stop_1 is stuck closed')
      h2_failed: call_operator('Holder stop_2 does not open')
      h3_failed: call_operator('Holder stop_3 is stuck closed')
      s1_failed: call_operator('Switch S1 is stuck')
  robot_handover:
    functions:
    - name: request_transport
      description: This call would request a transport robot to pick up a workpiece from the station.
      effect:
        type: robot_request
        module: robot
    events:
    - id: robot_request_sent
      trigger:
        kind: outcome
        function: request_transport
        outcome: sent
      source: Operator
      text: A request was sent to the robot to pick up and transport the workpiece.
    - id: robot_request_failed
      trigger:
        kind: outcome
        function: request_transport
        outcome: failed
      text: The request fails to be sent to the robot.
    expected_reactions:
      robot_request_failed: call_operator('Request to the robot not sent')
modules:
  storage_station:
    name: Storage Station
    role: responsible for storing workpieces on its shelves, retrieving requested workpieces onto carriers, importing arriving
      workpieces into storage and managing material transport on conveyors within the Storage Station
    capabilities:
    - retrieve a '<workpiece>' from the storage station
    - import a '<workpiece>' into the storage station
    use:
    - common
    - transfer_line
    origin:
    - 0.0
    - 0.0
    components:
    - kind: conveyor
      id: CV3
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      feeds: inspection_station.CV4
      description: Conveyor CV3 connects to Conveyor CV4 at one end. Conveyor CV3 connects to an export verification point
        at Holder stop_1 in between and to the exit point of the storage station towards the Quality Cell at the other end.
    - kind: shelf_storage
      id: shelves
      origin:
      - 0.1
      - 0.4
      rows:
      - A
      - B
      - C
      columns:
      - 11
      - 12
      - 13
      - 14
      - 15
      description: The shelf storage holds workpieces at positions such as A_13 (rows A to C, columns 11 to 15).
    - kind: robot_arm
      id: arm
      base:
      - 0.4
      - 0.22
      storage: shelves
      positions:
        carrier:
          holder: stop_2
      pick_time: 2.0
      place_time: 1.0
      reset_time: 2.0
      description: A robot arm moves workpieces between the shelves and the carrier held at Holder stop_2.
    functions:
    - name: lookup_inventory_item_position
      description: This function is used to find the shelf position of a workpiece in the storage.
      params:
      - name: description
        type: string
        description: Description of the requested workpiece, e.g. 'white plastic cylinder'.
      examples:
      - lookup_inventory_item_position('white plastic cylinder')
      effect:
        type: query_inventory
        component: shelves
    - name: query_free_storage_shelf
      description: This function is used to find a free storage shelf.
      effect:
        type: query_free_shelf
        component: shelves
    - name: manipulator_picker_grab
      description: This function is used to let the robot arm pick the workpiece from a position (a shelf or the carrier).
      params:
      - name: position
        type: string
        description: A shelf id such as 'A_13', or 'carrier'.
        enum:
        - carrier
        - A_11
        - A_12
        - A_13
        - A_14
        - A_15
        - B_11
        - B_12
        - B_13
        - B_14
        - B_15
        - C_11
        - C_12
        - C_13
        - C_14
        - C_15
      examples:
      - manipulator_picker_grab('A_13')
      - manipulator_picker_grab('carrier')
      effect:
        type: arm_pick
        component: arm
    - name: manipulator_picker_put
      description: This function is used to let the robot arm place the workpiece it holds onto a position (a shelf or the
        carrier).
      params:
      - name: position
        type: string
        description: A shelf id such as 'A_13', or 'carrier'.
        enum:
        - carrier
        - A_11
        - A_12
        - A_13
        - A_14
        - A_15
        - B_11
        - B_12
        - B_13
        - B_14
        - B_15
        - C_11
        - C_12
        - C_13
        - C_14
        - C_15
      examples:
      - manipulator_picker_put('carrier')
      - manipulator_picker_put('A_13')
      effect:
        type: arm_place
        component: arm
    - name: manipulator_picker_home
      description: This function is used to move the robot arm back to its initial position.
      effect:
        type: arm_reset
        component: arm
    - name: RFID_check_item_info
      description: This function is used to read the RFID tag of the workpiece on the carrier at Holder stop_2 and verify
        it against the task.
      effect:
        type: rfid_verify
        component: ID1
    - name: import_check
      description: This function is used to read the RFID tag of an arriving workpiece and verify it against the description
        of the import task.
      params:
      - name: description
        type: string
        description: Description of the workpiece to import, e.g. 'red plastic cylinder'.
      examples:
      - import_check('red plastic cylinder')
      effect:
        type: rfid_verify
        component: ID1
    - name: export_check
      description: This function is used to verify that the workpiece at Holder stop_1 may leave the storage station.
      effect:
        type: export_verify
        component: ID1
    events:
    - id: inventory_found
      trigger:
        kind: outcome
        function: lookup_inventory_item_position
        outcome: found
      text: The '{{ data.description }}' is located at shelf '{{ data.position }}'.
    - id: inventory_missing
      trigger:
        kind: outcome
        function: lookup_inventory_item_position
        outcome: not_found
      text: No '{{ data.description }}' is available in the storage station.
    - id: free_shelf
      trigger:
        kind: outcome
        function: query_free_storage_shelf
        outcome: found
      text: The storage shelf {{ data.position }} is available.
    - id: no_free_shelf
      trigger:
        kind: outcome
        function: query_free_storage_shelf
        outcome: none
      text: No storage shelf is available.
    - id: pick_started
      trigger:
        kind: outcome
        function: manipulator_picker_grab
        outcome: started
      text: Robot arm has started picking the workpiece from position {{ data.position }}.
    - id: pick_finished
      trigger:
        kind: outcome
        function: manipulator_picker_grab
        outcome: finished
      text: Robot arm has successfully completed picking the workpiece from position {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: manipulator_picker_grab
        outcome: failed
      text: Robot arm encountered an exception while picking the workpiece from position {{ data.position }}.
    - id: place_finished
      trigger:
        kind: outcome
        function: manipulator_picker_put
        outcome: finished
      text: Robot arm has successfully completed placing the workpiece onto position '{{ data.position }}'.
    - id: place_failed
      trigger:
        kind: outcome
        function: manipulator_picker_put
        outcome: failed
      text: Robot arm encountered an exception while placing the workpiece onto position '{{ data.position }}'.
    - id: reset_finished
      trigger:
        kind: outcome
        function: manipulator_picker_home
        outcome: finished
      text: Robot arm has successfully completed the reset process.
    - id: rfid_verified
      trigger:
        kind: outcome
        component: ID1
        outcome: verified
      text: ID1 reads the RFID tag of the workpiece, information of the workpiece is verified.
    - id: rfid_failed
      trigger:
        kind: outcome
        component: ID1
        outcome: failed
      text: ID1 fails to read the RFID tag of the workpiece.
    - id: export_verified
      trigger:
        kind: outcome
        function: export_check
        outcome: verified
      text: This workpiece is verified to export from the storage station.
    - id: export_rejected
      trigger:
        kind: outcome
        function: export_check
        outcome: not_verified
      text: This workpiece is not verified to export from the storage station.
    interlocks:
    - id: arm_moving
      text: the robot arm is still moving
      blocks:
      - manipulator_picker_grab
      - manipulator_picker_put
      - manipulator_picker_home
      on_calls:
      - manipulator_picker_grab
      - manipulator_picker_put
      - manipulator_picker_home
      until:
      - pick_finished
      - pick_failed
      - place_finished
      - place_failed
      - reset_finished
      timeout_s: 30
    expected_reactions:
      inventory_missing: call_operator('Requested workpiece {{ data.description }} is not in storage')
      no_free_shelf: call_operator('No free storage shelf')
      pick_failed: call_operator('Robot arm pick fault')
      place_failed: call_operator('Robot arm place fault')
      rfid_failed: call_operator('RFID reader ID1 cannot read the tag')
    sop:
    - name: retrieval
      done:
      - bg27_off
      title: Retrieval task (a carrier arrives empty and leaves with the workpiece)
      steps:
      - when: bg56_on
        do: move_line_1('forward', 13)
        text: Once the sensor BG56 detects the carrier at the infeed of conveyor CV4, transport it on conveyor CV4 for 13
          seconds to the holder stop_2.
      - when: bg51_on
        do: lookup_inventory_item_position('{{ task.workpiece }}')
        text: If the sensor S10 detects the carrier at the holder stop_2, query the position of the requested workpiece in
          the inventory.
      - when: inventory_found
        do: manipulator_picker_grab('{{ data.position }}')
        text: When the position of the workpiece is known, let the robot arm pick the workpiece from that position.
      - when: pick_finished
        do: manipulator_picker_put('carrier')
        text: As soon as the picking is complete, let the robot arm place the workpiece onto the carrier.
      - when: place_finished
        do: manipulator_picker_home()
        text: After the placing is complete, reset the robot arm.
      - when: reset_finished
        do: RFID_check_item_info()
        text: If the reset is complete, verify the workpiece information with the RFID reader ID1.
      - when: rfid_verified
        do: move_line_1('forward', 8)
        text: After the workpiece information is verified, move the workpiece on conveyor CV4 for 8 seconds.
      - when: c1_started
        do: open_stop_2()
        text: As soon as conveyor CV4 starts running, release the holder stop_2.
      - when: bg57_on
        do: move_line_1('forward', 2)
        text: When the sensor S20 sees the workpiece at the outlet of conveyor CV4, transport it on conveyor CV4 for 2 seconds.
      - when: bg26_on
        do: move_line_2('forward', 13)
        text: Once the sensor S30 reports the workpiece at the infeed of conveyor CV3, move it on conveyor CV3 for 13 seconds.
      - when: bg21_on
        do: export_check()
        text: When the workpiece arrives at the holder stop_1 (S40), verify that it may be exported.
      - when: export_verified
        do: move_line_2('forward', 8)
        text: As soon as the workpiece is verified to export, transport it on conveyor CV3 for 8 seconds.
      - when: c2_started
        do: open_stop_1()
        text: If conveyor CV3 starts running, open the holder stop_1.
      - when: export_rejected
        do: call_operator('Workpiece not cleared for export')
        text: If the workpiece is not verified to export, alert the supervisor.
      - when: bg27_on
        do: move_line_2('forward', 2)
        text: When the sensor S70 sees the workpiece at the outlet of conveyor CV3, carry it on conveyor CV3 for 2 seconds.
    - name: import
      done:
      - reset_finished
      title: Import task (a workpiece arrives to be stored)
      steps:
      - when: bg56_on
        do: move_line_1('forward', 13)
        text: When the sensor BG56 detects the workpiece at the infeed of conveyor CV4, move it on conveyor CV4 for 13 seconds
          to the holder stop_2.
      - when: bg51_on
        do: import_check('{{ task.workpiece }}')
        text: When the sensor S10 detects the workpiece at the holder stop_2, verify the workpiece against the import task.
      - when: rfid_verified
        do: query_free_storage_shelf()
        text: When the workpiece is verified, query a free storage shelf.
      - when: free_shelf
        do: manipulator_picker_grab('carrier')
        text: When a free shelf is known, let the robot arm pick the workpiece from the carrier.
      - when: pick_finished
        do: manipulator_picker_put('{{ memory.free_shelf.position }}')
        text: When the picking is complete, let the robot arm place the workpiece onto the free shelf.
      - when: place_finished
        do: manipulator_picker_home()
        text: When the placing is complete, reset the robot arm.
  inspection_station:
    name: Quality Cell
    role: responsible for the quality inspection of workpieces coming from a Storage Station and managing material transport
      on conveyors within the Quality Cell
    capabilities:
    - inspect the workpiece and load the workpiece on transport robot
    use:
    - common
    - transfer_line
    - robot_handover
    origin:
    - 1.8
    - 0.0
    components:
    - kind: conveyor
      id: CV4
      start:
      - 0.0
      - 0.0
      end:
      - 0.8
      - 0.0
      speed: 0.1
      feeds: CV3
      description: Conveyor CV4 connects to the exit point of a storage station at one end. Conveyor CV4 connects to an inspection
        point in between. Conveyor CV4 connects to Conveyor CV3 at the other end.
    - kind: conveyor
      id: CV3
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      description: Conveyor CV3 connects to the Conveyor CV4 at one end. Conveyor CV3 connects to an export verification point
        in between. Conveyor CV3 connects to Conveyor CV1 in between. Conveyor CV3 connects to Conveyor CV2 in between. Conveyor
        CV3 connects to the entrance point of a storage station at the other end.
    - kind: proximity_sensor
      id: BG56
      conveyor: CV4
      at: 0.03
      description: BG56 is a proximity sensor located at one end of the Conveyor CV4; it can detect the presence of a workpiece
        near the exit point of a storage station.
    - kind: proximity_sensor
      id: S70
      conveyor: CV3
      at: 0.87
      description: S70 is a proximity sensor located at one end of the Conveyor CV3; it can detect the presence of a workpiece
        near the entrance point of a storage station.
    - kind: process_machine
      id: inspector
      process: inspection
      holder: stop_2
      position:
      - 0.4
      - 0.15
      duration: 4.0
      description: An inspection unit checks the workpiece held at Holder stop_2 of the inspection point.
    functions:
    - name: RFID_read_item_info
      description: The function is called to gather data about the workpiece.
      effect:
        type: rfid_read
        component: ID1
    - name: request_inspection_service
      description: This function is used to initiate an inspection process based on specific details provided about a workpiece.
      params:
      - name: description
        type: string
        free_text: true
        description: Provides detailed information about the workpiece and the specific inspection criteria or checks that
          need to be conducted.
      examples:
      - request_inspection_service('check the dimensions and the surface of the white plastic cylinder')
      effect:
        type: machine_run
        component: inspector
      stamps:
      - result: inspected
    events:
    - id: info_retrieved
      trigger:
        kind: outcome
        function: RFID_read_item_info
        outcome: read
      text: 'The information of the workpiece is retrieved: {{ data.info }}'
    - id: info_failed
      trigger:
        kind: outcome
        function: RFID_read_item_info
        outcome: failed
      text: The information of the workpiece fails to be retrieved.
    - id: inspection_checked
      trigger:
        kind: outcome
        function: request_inspection_service
        outcome: finished
      text: The workpiece is successfully checked.
    - id: inspection_failed
      trigger:
        kind: outcome
        function: request_inspection_service
        outcome: failed
      text: The inspection of the workpiece has failed.
    expected_reactions:
      info_failed: call_operator('RFID reader ID1 cannot read the tag')
      inspection_failed: call_operator('Inspection failure')
    sop:
    - name: inspection
      done:
      - robot.loaded
      title: Inspection task
      steps:
      - when: bg56_on
        do: move_line_1('forward', 13)
        text: After the sensor BG56 reports the workpiece at the infeed of conveyor CV4, transport the workpiece on conveyor
          CV4 for 13 seconds to the inspection point.
      - when: bg51_on
        do: RFID_read_item_info()
        text: If the sensor S10 detects the workpiece, read the workpiece information.
      - when: info_retrieved
        do: request_inspection_service('{{ data.info }}')
        text: When the workpiece information is successfully retrieved, request the inspection service.
      - when: inspection_checked
        do: move_line_1('forward', 8)
        text: When the inspection service is successfully completed, transport the workpiece on conveyor CV4 for 8 seconds.
      - when: c1_started
        do: open_stop_2()
        text: When conveyor CV4 starts running, lower the holder stop_2.
      - when: bg57_on
        do: move_line_1('forward', 2)
        text: When the sensor S20 sees the workpiece at the end of conveyor CV4, transport the workpiece on conveyor CV4 for
          2 seconds.
      - when: bg26_on
        do: move_line_2('forward', 13)
        text: Once the sensor S30 detects the workpiece at the end of conveyor CV3, transport the workpiece on conveyor CV3
          for 13 seconds.
      - when: bg21_on
        do: request_transport()
        text: When the workpiece arrives at sensor S40, request a transport robot to pick up the workpiece.
      - when: robot.docked_station
        do: set_switch('reject')
        text: When the transport robot has docked with the Quality Cell, actuate the switch to reject and direct the path
          to conveyor CV1.
      - when: s1_divert
        do: move_line_2('forward', 8)
        text: When the switch is set to divert the workpiece, move the workpiece on conveyor CV3 for 8 seconds.
      - when: c2_started
        do: open_stop_1()
        text: When conveyor CV3 begins to run, lower the holder stop_1.
      - when: bg21_off
        do: move_line_4('forward', 8)
        text: When the sensor S40 no longer detects the workpiece, start conveyor CV1 for 8 seconds.
  cnc_station:
    name: CNC Station
    role: responsible for machining workpieces (drilling and milling) according to the task's parameters and managing material
      transport on conveyors within the CNC Station
    capabilities:
    - 'process the workpiece with the parameter {''material'': ''<Plastic|Metal|Aluminium|Wood>'', ''processing'': ''<Drilling|Milling>'',
      ''spindle_rpm'': 1200, ''cutting_depth'': 1.0, ''cutting_length'': 12}'
    use:
    - common
    - transfer_line
    - robot_handover
    origin:
    - 1.8
    - 2.0
    components:
    - kind: process_machine
      id: cnc
      process: cnc
      holder: stop_1
      position:
      - 1.25
      - 0.2
      duration: 12.0
      description: A CNC machine next to Holder stop_1 drills or mills the workpiece loaded into it.
    functions:
    - name: item_verify_cnc
      description: This function is used to check that the workpiece at Holder stop_2 matches the CNC task.
      effect:
        type: machine_check
        component: cnc
    - name: CNC_status_verify
      description: This function is used to check that the CNC machine is ready for machining work.
      effect:
        type: machine_status
        component: cnc
    - name: fetch_item
      description: This function is used to load the workpiece at Holder stop_1 into the CNC machine.
      effect:
        type: machine_load
        component: cnc
    - name: move_CNC
      description: This function is used to start the CNC machining process with the task's parameters.
      call_style: keyword
      params:
      - name: tool
        type: string
        enum:
        - drill
        - mill
        description: The tool to use.
      - name: spindle_rpm
        type: int
        min: 100
        max: 10000
        typical:
        - 1200
        description: Spindle speed in revolutions per minute.
      - name: cutting_depth
        type: float
        min: 0.1
        max: 20
        typical:
        - 1.0
        description: Cutting depth in millimetres.
      - name: cutting_length
        type: float
        min: 1
        max: 200
        typical:
        - 12
        description: Cutting length in millimetres.
      examples:
      - move_CNC(tool='drill', spindle_rpm=1200, cutting_depth=1.0, cutting_length=12)
      effect:
        type: machine_run
        component: cnc
      stamps:
      - result: drilled
        when:
          tool: drill
      - result: milled
        when:
          tool: mill
    - name: hand_over_item
      description: This function is used to unload the workpiece out of the CNC machine back onto Holder stop_1.
      effect:
        type: machine_unload
        component: cnc
    events:
    - id: cnc_verified
      trigger:
        kind: outcome
        function: item_verify_cnc
        outcome: verified
      text: This workpiece is verified for further processing.
    - id: cnc_not_verified
      trigger:
        kind: outcome
        function: item_verify_cnc
        outcome: not_verified
      text: This workpiece is not verified for further processing.
    - id: cnc_ready
      trigger:
        kind: outcome
        function: CNC_status_verify
        outcome: ready
      text: The CNC station is ready for machining work.
    - id: cnc_not_ready
      trigger:
        kind: outcome
        function: CNC_status_verify
        outcome: not_ready
      text: The CNC station is not ready for machining work.
    - id: cnc_loaded
      trigger:
        kind: outcome
        function: fetch_item
        outcome: loaded
      text: The workpiece is loaded into CNC machine.
    - id: cnc_started
      trigger:
        kind: outcome
        function: move_CNC
        outcome: started
      text: CNC processing has started.
    - id: cnc_finished
      trigger:
        kind: outcome
        function: move_CNC
        outcome: finished
      text: CNC processing is finished.
    - id: cnc_failed
      trigger:
        kind: outcome
        function: move_CNC
        outcome: failed
      text: CNC processing has encountered unexpected events and stopped.
    - id: cnc_unloaded
      trigger:
        kind: outcome
        function: hand_over_item
        outcome: unloaded
      text: The workpiece is unloaded out of CNC machine.
    interlocks:
    - id: cnc_running
      text: the CNC machine is processing
      blocks:
      - fetch_item
      - move_CNC
      - hand_over_item
      on_calls:
      - move_CNC
      until:
      - cnc_finished
      - cnc_failed
      timeout_s: 300
    expected_reactions:
      cnc_not_verified: call_operator('Workpiece rejected for CNC')
      cnc_not_ready: call_operator('CNC station unavailable')
      cnc_failed: call_operator('CNC processing failure')
    sop:
    - name: machining
      done:
      - robot.loaded
      title: Machining task
      steps:
      - when: bg56_on
        do: move_line_1('forward', 13)
        text: As soon as the sensor BG56 sees the workpiece at the infeed of conveyor CV4, transport it on conveyor CV4 for
          13 seconds to the holder stop_2.
      - when: bg51_on
        do: item_verify_cnc()
        text: If the sensor S10 detects the workpiece, check the workpiece for the CNC task.
      - when: cnc_verified
        do: CNC_status_verify()
        text: When the workpiece is accepted for processing, query the status of the CNC machine.
      - when: cnc_ready
        do: move_line_1('forward', 8)
        text: If the CNC station is ready, transport the workpiece on conveyor CV4 for 8 seconds.
      - when: c1_started
        do: open_stop_2()
        text: When conveyor CV4 begins to run, lower the holder stop_2.
      - when: bg57_on
        do: move_line_1('forward', 2)
        text: After the sensor S20 reports the workpiece at the outlet of conveyor CV4, transport it on conveyor CV4 for 2
          seconds.
      - when: bg26_on
        do: move_line_2('forward', 13)
        text: When the sensor S30 reports the workpiece at the infeed of conveyor CV3, carry it on conveyor CV3 for 13 seconds.
      - when: bg21_on
        do: fetch_item()
        text: After the workpiece arrives at sensor S40, load it into the CNC machine.
      - when: cnc_loaded
        do: move_CNC(tool='{{ 'mill' if task.processing == 'Milling' else 'drill' }}', spindle_rpm={{ task.spindle_rpm }},
          cutting_depth={{ task.cutting_depth }}, cutting_length={{ task.cutting_length }})
        text: When the workpiece is loaded, run the CNC process with the task's parameters as keyword arguments (tool 'drill'
          for Drilling, 'mill' for Milling).
        reason: 'The workpiece is loaded and the task says {{ task.processing }}: run the CNC with tool ''{{ ''mill'' if task.processing
          == ''Milling'' else ''drill'' }}'' and the task''s parameters.'
      - when: cnc_finished
        do: hand_over_item()
        text: If the CNC processing is finished, hand over the workpiece.
      - when: cnc_unloaded
        do: request_transport()
        text: When the workpiece is unloaded, request a transport robot to pick up the workpiece.
      - when: robot.docked_station
        do: set_switch('reject')
        text: When the transport robot has docked with the CNC Station, actuate the switch to reject and direct the path to
          conveyor CV1.
      - when: s1_divert
        do: move_line_2('forward', 8)
        text: When the switch is set to divert the workpiece, carry the workpiece on conveyor CV3 for 8 seconds.
      - when: c2_started
        do: open_stop_1()
        text: As soon as conveyor CV3 starts running, lower the holder stop_1.
      - when: bg21_off
        do: move_line_4('forward', 8)
        text: When the sensor S40 no longer detects the workpiece, start conveyor CV1 for 8 seconds.
  painting_station:
    name: Paint Cell
    role: responsible for painting workpieces delivered by the transport robot according to the task's colour and mode and
      managing material transport on conveyors within the Paint Cell
    capabilities:
    - 'paint the workpiece with the parameter {''color'': ''<red|blue|green|yellow|white|black>'', ''mode'': ''<full|triangle|stripe|dot>''}'
    use:
    - common
    - transfer_line
    origin:
    - 0.0
    - 2.0
    components:
    - kind: conveyor
      id: CV4
      start:
      - 0.0
      - 0.0
      end:
      - 0.8
      - 0.0
      speed: 0.1
      feeds: cnc_station.CV4
      description: Conveyor CV4 connects to the outlet of Conveyor CV3 at one end. Conveyor CV4 connects to the painting point
        at Holder stop_2 in between. Conveyor CV4 connects to the infeed of the CNC Station at the other end.
    - kind: conveyor
      id: CV3
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      feeds: CV4
      description: Conveyor CV3 connects to Conveyor CV4 at one end. Conveyor CV3 connects to a verification point at Holder
        stop_1 in between, to Conveyor CV2 in between and back to the infeed of Conveyor CV4 at the other end.
    - kind: process_machine
      id: painter
      process: painting
      holder: stop_2
      position:
      - 0.4
      - 0.15
      duration: 3.0
      load_time: 1.0
      description: A painting machine next to Holder stop_2 paints the workpiece loaded into it.
    functions:
    - name: item_verify_painting
      description: This function is used to check that the workpiece at Holder stop_1 matches the painting task.
      effect:
        type: machine_check
        component: painter
    - name: painting_status_verify
      description: This function is used to check that the painting machine is ready for painting work.
      effect:
        type: machine_status
        component: painter
    - name: fetch_item
      description: This function is used to load the workpiece at Holder stop_2 into the painting machine.
      effect:
        type: machine_load
        component: painter
    - name: move_painting
      description: This function is used to start the painting process with the task's colour and mode.
      call_style: keyword
      params:
      - name: color
        type: string
        enum:
        - red
        - blue
        - green
        - yellow
        - white
        - black
        description: Paint colour.
      - name: mode
        type: string
        enum:
        - full
        - triangle
        - stripe
        - dot
        description: Paint pattern.
      examples:
      - move_painting(color='red', mode='triangle')
      effect:
        type: machine_run
        component: painter
      stamps:
      - result: paint
        params:
        - color
        - mode
        colour: color
    - name: hand_over_item
      description: This function is used to unload the workpiece out of the painting machine back onto Holder stop_2.
      effect:
        type: machine_unload
        component: painter
    events:
    - id: paint_verified
      trigger:
        kind: outcome
        function: item_verify_painting
        outcome: verified
      text: This workpiece is verified for further processing.
    - id: paint_not_verified
      trigger:
        kind: outcome
        function: item_verify_painting
        outcome: not_verified
      text: This workpiece is not verified for further processing.
    - id: paint_ready
      trigger:
        kind: outcome
        function: painting_status_verify
        outcome: ready
      text: The paint cell is ready for painting work.
    - id: paint_not_ready
      trigger:
        kind: outcome
        function: painting_status_verify
        outcome: not_ready
      text: The paint cell is not ready for painting work.
    - id: paint_loaded
      trigger:
        kind: outcome
        function: fetch_item
        outcome: loaded
      text: The workpiece is loaded into the painting machine.
    - id: paint_started
      trigger:
        kind: outcome
        function: move_painting
        outcome: started
      text: Painting process has started.
    - id: paint_finished
      trigger:
        kind: outcome
        function: move_painting
        outcome: finished
      text: Painting process is finished.
    - id: paint_failed
      trigger:
        kind: outcome
        function: move_painting
        outcome: failed
      text: Painting process has encountered unexpected events and stopped.
    - id: paint_unloaded
      trigger:
        kind: outcome
        function: hand_over_item
        outcome: unloaded
      text: The workpiece is unloaded out of painting machine.
    interlocks:
    - id: painting_running
      text: the painting machine is painting
      blocks:
      - fetch_item
      - move_painting
      - hand_over_item
      on_calls:
      - move_painting
      until:
      - paint_finished
      - paint_failed
      timeout_s: 300
    expected_reactions:
      paint_not_verified: call_operator('Workpiece not verified for painting')
      paint_not_ready: call_operator('Paint Cell not available')
      paint_failed: call_operator('Painting failure')
    sop:
    - name: painting
      done:
      - bg57_off
      title: Painting task
      steps:
      - when: robot.docked_station
        do: move_line_3('forward', 8)
        text: When the robot has docked with the Paint Cell, transport the workpiece on conveyor CV2 for 8 seconds.
      - when: bg41_on
        do: move_line_2('forward', 13)
        text: When the sensor S60 sees the workpiece at the holder stop_3, run it on conveyor CV3 for 13 seconds.
      - when: c2_started
        do: open_stop_3()
        text: When conveyor CV3 starts running, lower the holder stop_3.
      - when: bg21_on
        do: item_verify_painting()
        text: If the sensor S40 sees the workpiece, check the workpiece for the painting task.
      - when: paint_verified
        do: painting_status_verify()
        text: Once the workpiece is verified for further processing, verify the state of the painting machine.
      - when: paint_ready
        do: move_line_2('forward', 8)
        text: After the paint cell is ready, carry the workpiece on conveyor CV3 for 8 seconds.
      - when: c2_started
        do: open_stop_1()
        text: When conveyor CV3 starts running, release the holder stop_1.
      - when: bg27_on
        do: move_line_2('forward', 2)
        text: When the sensor S70 detects the workpiece at the outlet of conveyor CV3, transport it on conveyor CV3 for 2
          seconds.
      - when: bg56_on
        do: move_line_1('forward', 13)
        text: As soon as the sensor BG56 detects the workpiece at the infeed of conveyor CV4, carry it on conveyor CV4 for
          13 seconds.
      - when: bg51_on
        do: fetch_item()
        text: When the sensor S10 detects the workpiece, load it into the painting machine.
      - when: paint_loaded
        do: move_painting(color='{{ task.color }}', mode='{{ task.mode }}')
        text: If the workpiece is loaded, run the painting process with the task's colour and mode as keyword arguments.
      - when: paint_finished
        do: hand_over_item()
        text: As soon as the painting process is finished, put the workpiece down.
      - when: paint_unloaded
        do: open_stop_2()
        text: After the workpiece is unloaded, release the holder stop_2.
      - when: bg57_on
        do: move_line_1('forward', 2)
        text: Once the sensor S20 sees the workpiece at the outlet of conveyor CV4, run it on conveyor CV4 for 2 seconds.
  robot:
    name: Robot
    role: responsible for the mobile transport robot that carries workpieces between the stations and to the user, docking
      at a station's exit conveyor CV1 to load and at its entrance conveyor CV2 to unload
    capabilities:
    - load the workpiece from <Storage Station|Quality Cell|CNC Station|Paint Cell> and transport it to <Storage Station|Quality
      Cell|CNC Station|Paint Cell|user>
    task_start: with_previous
    transport: true
    use:
    - common
    origin:
    - 5.6
    - 1.2
    components:
    - kind: mobile_robot
      id: robotino
      speed: 0.05
      home:
      - 0.0
      - 0.0
      load_time: 2.0
      unload_time: 2.0
      destinations:
        user:
        - -0.5
        - 2.0
        base:
        - 0.0
        - 0.0
      load_from: CV1
      unload_to: CV2
      description: A mobile transport robot that navigates between the stations, the user and its base, and loads or unloads
        one workpiece at a time.
    functions:
    - name: drive_to
      description: This function is used to let the robot navigate to a destination and dock there.
      params:
      - name: destination
        type: string
        enum:
        - Storage Station
        - Quality Cell
        - CNC Station
        - Paint Cell
        - user
        - base
        description: A station name, 'user' or 'base'.
      examples:
      - drive_to('Quality Cell')
      - drive_to('user')
      effect:
        type: navigate
        component: robotino
    - name: load
      description: This function is used to load the workpiece from the docked station onto the robot.
      effect:
        type: robot_load
        component: robotino
    - name: hand_over
      description: This function is used to unload the workpiece from the robot onto the docked station.
      effect:
        type: robot_unload
        component: robotino
    events:
    - id: inactivity_timeout
      trigger:
        kind: timeout
        after: 180
      text: Inactivity timeout.
    - id: request_received
      trigger:
        kind: request
      source: Operator
      text: Robot received a request from {{ data.station }} to transport workpieces.
    - id: navigating
      trigger:
        kind: outcome
        function: drive_to
        outcome: started
      text: Robot starts navigating to {{ data.destination }}.
    - id: docked_empty
      trigger:
        kind: outcome
        function: drive_to
        outcome: docked
        where:
          loaded: false
      text: The robot has docked with {{ data.destination }}.
    - id: docked_loaded
      trigger:
        kind: outcome
        function: drive_to
        outcome: docked
        where:
          loaded: true
      text: Robot has docked with {{ data.destination }}.
    - id: docked_station
      trigger:
        kind: outcome
        function: drive_to
        outcome: docked
      scopes:
      - '{{ '''' if data.destination == ''user'' else data.destination }}'
      text: '{{ ''Robot'' if data.loaded else ''The robot'' }} has docked with {{ data.destination }}.'
    - id: navigation_failed
      trigger:
        kind: outcome
        function: drive_to
        outcome: failed
      text: Communication failure.
    - id: loaded
      trigger:
        kind: outcome
        function: load
        outcome: loaded
      text: Robot confirms that the workpiece is securely loaded.
    - id: load_failed
      trigger:
        kind: outcome
        function: load
        outcome: failed
      text: Robot fails to load the workpiece.
    - id: unloaded
      trigger:
        kind: outcome
        function: hand_over
        outcome: unloaded
      text: The workpiece is unloaded.
    - id: unload_failed
      trigger:
        kind: outcome
        function: hand_over
        outcome: failed
      text: Robot fails to unload the workpiece.
    interlocks:
    - id: robot_moving
      text: the robot is still on its way
      blocks:
      - drive_to
      - load
      - hand_over
      on_calls:
      - drive_to
      until:
      - docked_empty
      - docked_loaded
      - navigation_failed
      timeout_s: 300
    - id: robot_handling
      text: the robot is still loading or unloading
      blocks:
      - drive_to
      - load
      - hand_over
      on_calls:
      - load
      - hand_over
      until:
      - loaded
      - load_failed
      - unloaded
      - unload_failed
      timeout_s: 60
    expected_reactions:
      navigation_failed: call_operator('Robot communication lost')
      load_failed: call_operator('Robot could not load the workpiece')
      unload_failed: call_operator('Robot could not unload the workpiece')
    sop:
    - name: transport
      done:
      - unloaded
      title: Transport task
      steps:
      - when: request_received
        do: drive_to('{{ data.station }}')
        text: If a request is received from a station, navigate to the requesting station.
      - when: docked_empty
        do: load()
        text: When the robot has docked with the pick-up station, take the workpiece.
      - when: loaded
        do: drive_to('{{ task.destination }}')
        text: Once the workpiece is securely loaded, navigate to the destination of the task.
      - when: docked_loaded
        do: hand_over()
        text: When the robot has docked with the destination, hand over the workpiece.
planning:
  plans_for: the automation modules and the transport robot
  rules:
  - A workpiece leaves the Storage Station on conveyors into the station next to it; between any other two stations, and to
    the user, the transport robot carries it.
  - 'Every robot transfer is its own task for the Robot: "load the workpiece from <station> and transport it to <station or
    user>".'
  - 'Use the exact task wording of the capabilities above, filling in the order''s details: <a|b> means one of a or b, <name>
    a value from the order.'
  - The MES checks the transfers against the plant's conveyor links and routes them itself.
task_patterns:
- (?P<_quote>['"])(?P<workpiece>(?:(?!(?P=_quote)).)+)(?P=_quote)
- '\bfrom (?:the )?(?P<origin>.+?)(?: and |,|\.$|$)'
- .*\bto (?:the )?(?P<destination>[^,]+?)\.?$
planning_examples:
- order: take a black metal cube out of storage, inspect it, mill it, paint it blue with stripes and bring it to me
  tasks:
  - module: storage_station
    task: retrieve a 'black metal cube' from the storage station
  - module: inspection_station
    task: inspect the workpiece and load the workpiece on transport robot
  - module: robot
    task: load the workpiece from Quality Cell and transport it to Paint Cell
  - module: painting_station
    task: 'paint the workpiece with the parameter {''color'': ''blue'', ''mode'': ''stripe''}'
  - module: cnc_station
    task: 'process the workpiece with the parameter {''material'': ''Metal'', ''processing'': ''Milling'', ''spindle_rpm'':
      1200, ''cutting_depth'': 1.0, ''cutting_length'': 12}'
  - module: robot
    task: load the workpiece from CNC Station and transport it to user
agents:
  storage_operator:
    role: operator
    module: storage_station
    model: operator
    template: operator_compact.j2
  inspection_operator:
    role: operator
    module: inspection_station
    model: operator
    template: operator_compact.j2
  cnc_operator:
    role: operator
    module: cnc_station
    model: operator
    template: operator_compact.j2
  painting_operator:
    role: operator
    module: painting_station
    model: operator
    template: operator_compact.j2
  robot_operator:
    role: operator
    module: robot
    model: operator
    template: operator_compact.j2
    subscription:
      include:
      - scopes:
        - Robot
        levels:
        - control
        - planning
      - patterns:
        - ^S50 detects
  manager:
    role: manager
    model: manager
    subscription:
      include:
      - levels:
        - planning
      - scopes:
        - MES
  summarizer:
    role: summarizer
    subscription:
      include:
      - {}
