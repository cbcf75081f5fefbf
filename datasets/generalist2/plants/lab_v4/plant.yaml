# Plant variant lab_v4 (shopfloor plant mutate); edits in variant.json.
plant:
  name: lab_v4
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
    - name: notify_shift_lead
      description: This function is used within automation systems to notify a human supervisor about specific issues or events
        that require attention.
      params:
      - name: reason
        type: string
        free_text: true
        description: Provides detailed information about specific issues.
      examples:
      - notify_shift_lead('Holder HD103 failure')
      effect:
        type: alert
    - name: emergency_stop
      description: This function is used to halt all machine activity in an emergency.
      effect:
        type: emergency_stop
    - name: idle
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
        function: notify_shift_lead
        outcome: sent
      text: 'The supervisor is alerted: {{ data.reason }}.'
      source: Operator
    - id: emergency_stopped
      trigger:
        kind: outcome
        function: emergency_stop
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
      electrical_failure: notify_shift_lead('Electrical failure of the module')
      inactivity_timeout: notify_shift_lead('Inactivity timeout, no progress')
  transfer_line:
    description: Four time-driven conveyors with holders H1-HD101, switch W1 and sensors.
    components:
    - kind: conveyor
      id: belt_d
      start:
      - 0.0
      - 0.0
      end:
      - 0.8
      - 0.0
      speed: 0.1
      feeds: belt_a
      description: Conveyor belt_d runs from the station's infeed to the processing point at Holder HD103 in between and connects
        to Conveyor belt_a at the other end.
    - kind: conveyor
      id: belt_a
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      description: Conveyor belt_a connects to Conveyor belt_d at one end. Conveyor belt_a connects to an export verification
        point at Holder H1 in between, to Conveyor belt_b through Switch W1 and to Conveyor C3 in between.
    - kind: conveyor
      id: C3
      start:
      - 1.0
      - 0.45
      end:
      - 1.0
      - 0.05
      speed: 0.1
      feeds: belt_a
      feeds_at: 0.15
      description: Conveyor C3 connects to the entrance of the station, where the transport robot unloads, at one end. Conveyor
        C3 connects to Conveyor belt_a at the other end.
    - kind: conveyor
      id: belt_b
      start:
      - 1.35
      - -0.05
      end:
      - 1.35
      - -0.45
      speed: 0.1
      description: Conveyor belt_b connects to Conveyor belt_a at one end and to the exit of the station, where the transport
        robot loads, at the other end.
    - kind: proximity_sensor
      id: PX21
      conveyor: belt_d
      at: 0.03
      description: PX21 is a proximity sensor located at the infeed end of the Conveyor belt_d; it can detect the presence
        of a workpiece or a carrier.
    - kind: proximity_sensor
      id: PX28
      conveyor: belt_d
      at: 0.4
      description: PX28 is a proximity sensor located in the middle of the Conveyor belt_d at the Holder HD103; it can detect
        the presence of a workpiece or a carrier.
    - kind: rfid_reader
      id: ID11
      conveyor: belt_d
      at: 0.4
      description: ID11 is an RFID sensor located in the middle of the Conveyor belt_d at Holder HD103; it can read the workpiece
        information.
    - kind: proximity_sensor
      id: PX26
      conveyor: belt_d
      at: 0.77
      description: PX26 is a proximity sensor located at the outlet end of the Conveyor belt_d; it can detect the presence
        of a workpiece.
    - kind: proximity_sensor
      id: PX24
      conveyor: belt_a
      at: 0.03
      description: PX24 is a proximity sensor located at the infeed end of the Conveyor belt_a; it can detect the presence
        of a workpiece.
    - kind: proximity_sensor
      id: BG21
      conveyor: belt_a
      at: 0.4
      description: BG21 is a proximity sensor located in the middle of the Conveyor belt_a; it can detect the presence of
        a workpiece before Holder H1 of the export verification point.
    - kind: proximity_sensor
      id: PX22
      conveyor: belt_a
      at: 0.87
      description: PX22 is a proximity sensor located at the outlet end of the Conveyor belt_a; it can detect the presence
        of a workpiece.
    - kind: proximity_sensor
      id: PX23
      conveyor: C3
      at: 0.3
      description: PX23 is a proximity sensor located in the middle of the Conveyor C3; it can detect the presence of a workpiece
        before Holder HD101.
    - kind: proximity_sensor
      id: BG42
      conveyor: belt_b
      at: 0.2
      description: BG42 is a proximity sensor located in the middle of the Conveyor belt_b; it can detect the presence of
        a workpiece.
    - kind: holder
      id: H1
      conveyor: belt_a
      at: 0.4
      release_time: 3.0
      description: H1 is a holder located in the middle of the Conveyor belt_a; Holder H1 can hold the workpiece in position,
        preparing it for export. Holder H1 is normally at holding position.
    - kind: holder
      id: HD103
      conveyor: belt_d
      at: 0.4
      release_time: 3.0
      description: HD103 is a holder located in the middle of the Conveyor belt_d; Holder HD103 can hold the workpiece in
        position, fixing it at the processing point. Holder HD103 is normally at holding position.
    - kind: holder
      id: HD101
      conveyor: C3
      at: 0.3
      release_time: 3.0
      description: HD101 is a holder located in the middle of the Conveyor C3; Holder HD101 can hold the workpiece in position.
        Holder HD101 is normally at holding position.
    - kind: switch
      id: W1
      conveyor: belt_a
      at: 0.5
      divert_to: belt_b
      diverting:
      - branch
      passing:
      - straight
      description: W1 is a switch located in the middle of the Conveyor belt_a and after the Holder H1; Switch W1 can divert
        the workpiece path from Conveyor belt_a to Conveyor belt_b if actuated.
    functions:
    - name: move_belt_1
      description: This function is used to start Conveyor belt_d and run it for a specified duration in a specified direction.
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
      - move_belt_1('forward', 13)
      - move_belt_1('forward', 2)
      - move_belt_1('reverse', 2)
      effect:
        type: conveyor_run
        component: belt_d
    - name: conveyor_2_run
      description: This function is used to start Conveyor belt_a and run it for a specified duration in a specified direction.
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
      - conveyor_2_run('forward', 13)
      - conveyor_2_run('forward', 2)
      - conveyor_2_run('reverse', 2)
      effect:
        type: conveyor_run
        component: belt_a
    - name: move_belt_3
      description: This function is used to start Conveyor C3 and run it for a specified duration in a specified direction.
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
      - move_belt_3('forward', 8)
      - move_belt_3('forward', 2)
      effect:
        type: conveyor_run
        component: C3
    - name: move_belt_4
      description: This function is used to start Conveyor belt_b and run it for a specified duration in a specified direction.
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
      - move_belt_4('forward', 8)
      effect:
        type: conveyor_run
        component: belt_b
    - name: open_H1
      description: This function is used to disengage Holder H1 for 3 seconds, thereby releasing the workpiece held in position.
      effect:
        type: holder_release
        component: H1
    - name: open_HD103
      description: This function is used to disengage Holder HD103 for 3 seconds, thereby releasing the workpiece held in
        position.
      effect:
        type: holder_release
        component: HD103
    - name: open_HD101
      description: This function is used to disengage Holder HD101 for 3 seconds, thereby releasing the workpiece held in
        position.
      effect:
        type: holder_release
        component: HD101
    - name: set_switch
      description: This function commands a switch mechanism that determines whether the workpiece continues on its current
        path on Conveyor belt_a or is diverted to Conveyor belt_b.
      params:
      - name: action
        type: string
        enum:
        - branch
        - straight
        description: '"branch" to redirect the workpiece to Conveyor belt_b, or "straight" to allow it to remain on Conveyor
          belt_a.'
      examples:
      - set_switch('branch')
      effect:
        type: switch_set
        component: W1
    events:
    - id: bg56_on
      trigger:
        kind: rising
        component: PX21
      text: PX21 registers a {{ object }} at the infeed of conveyor belt_d.
    - id: bg56_off
      trigger:
        kind: falling
        component: PX21
      text: A {{ object }} has passed PX21.
    - id: bg51_on
      trigger:
        kind: rising
        component: PX28
      text: PX28 registers a {{ object }} at the holder HD103 on conveyor belt_d.
    - id: bg51_off
      trigger:
        kind: falling
        component: PX28
      text: A {{ object }} passes PX28.
    - id: bg57_on
      trigger:
        kind: rising
        component: PX26
      text: PX26 sees a {{ object }} at the outlet of conveyor belt_d.
    - id: bg57_off
      trigger:
        kind: falling
        component: PX26
      text: A {{ object }} passes PX26.
    - id: bg26_on
      trigger:
        kind: rising
        component: PX24
      text: PX24 detects a {{ object }} at the infeed of the conveyor belt_a.
    - id: bg26_off
      trigger:
        kind: falling
        component: PX24
      text: A {{ object }} passes PX24.
    - id: bg21_on
      trigger:
        kind: rising
        component: BG21
      text: BG21 detects a {{ object }} at the Holder H1 on conveyor belt_a.
    - id: bg21_off
      trigger:
        kind: falling
        component: BG21
      text: A {{ object }} passes BG21.
    - id: bg27_on
      trigger:
        kind: rising
        component: PX22
      text: PX22 registers a {{ object }} at the outlet of the conveyor belt_a.
    - id: bg27_off
      trigger:
        kind: falling
        component: PX22
      text: A {{ object }} has passed PX22.
    - id: bg41_on
      trigger:
        kind: rising
        component: PX23
      text: PX23 registers a {{ object }} at the holder HD101.
    - id: bg41_off
      trigger:
        kind: falling
        component: PX23
      text: A {{ object }} passes PX23.
    - id: bg42_on
      trigger:
        kind: rising
        component: BG42
      text: BG42 detects a {{ object }} on conveyor belt_b.
    - id: bg42_off
      trigger:
        kind: falling
        component: BG42
      text: A {{ object }} passes BG42.
    - id: c1_started
      trigger:
        kind: outcome
        component: belt_d
        outcome: started
      source: Operator
      text: Conveyor belt_d starts running for {{ data.time }} seconds.
    - id: c2_started
      trigger:
        kind: outcome
        component: belt_a
        outcome: started
      source: Operator
      text: Conveyor belt_a starts running for {{ data.time }} seconds.
    - id: c3_started
      trigger:
        kind: outcome
        component: C3
        outcome: started
      source: Operator
      text: Conveyor C3 is running for {{ data.time }} seconds.
    - id: c4_started
      trigger:
        kind: outcome
        component: belt_b
        outcome: started
      source: Operator
      text: Conveyor belt_b starts running for {{ data.time }} seconds.
    - id: c1_failed
      trigger:
        kind: outcome
        component: belt_d
        outcome: failed
      text: Conveyor belt_d fails to move {{ data.direction }}.
    - id: c2_failed
      trigger:
        kind: outcome
        component: belt_a
        outcome: failed
      text: Conveyor belt_a does not move {{ data.direction }}.
    - id: c3_failed
      trigger:
        kind: outcome
        component: C3
        outcome: failed
      text: Conveyor C3 fails to move {{ data.direction }}.
    - id: c4_failed
      trigger:
        kind: outcome
        component: belt_b
        outcome: failed
      text: Conveyor belt_b fails to move {{ data.direction }}.
    - id: h1_released
      trigger:
        kind: outcome
        component: H1
        outcome: released
      text: Holder H1 is open.
    - id: h1_raised
      trigger:
        kind: outcome
        component: H1
        outcome: raised
      text: Holder H1 is closed again.
    - id: h1_failed
      trigger:
        kind: outcome
        component: H1
        outcome: failed
      text: Holder H1 fails to be released.
    - id: h2_released
      trigger:
        kind: outcome
        component: HD103
        outcome: released
      text: Holder HD103 is released.
    - id: h2_raised
      trigger:
        kind: outcome
        component: HD103
        outcome: raised
      text: Holder HD103 is raised.
    - id: h2_failed
      trigger:
        kind: outcome
        component: HD103
        outcome: failed
      text: Holder HD103 does not open.
    - id: h3_released
      trigger:
        kind: outcome
        component: HD101
        outcome: released
      text: Holder HD101 is released.
    - id: h3_raised
      trigger:
        kind: outcome
        component: HD101
        outcome: raised
      text: Holder HD101 is raised.
    - id: h3_failed
      trigger:
        kind: outcome
        component: HD101
        outcome: failed
      text: Holder HD101 fails to be released.
    - id: s1_divert
      trigger:
        kind: outcome
        component: W1
        outcome: set
        where:
          action: branch
      text: Switch is set to divert the workpieces.
    - id: s1_continue
      trigger:
        kind: outcome
        component: W1
        outcome: set
        where:
          action: straight
      text: Switch is set to let the workpieces continue.
    - id: s1_failed
      trigger:
        kind: outcome
        component: W1
        outcome: failed
      text: Switch fails to divert.
    expected_reactions:
      c1_failed: notify_shift_lead('Conveyor belt_d fails to move')
      c2_failed: notify_shift_lead('Conveyor belt_a does not move')
      c3_failed: notify_shift_lead('Conveyor C3 fails to move')
      c4_failed: notify_shift_lead('Conveyor belt_b does not move')
      h1_failed: notify_shift_lead('Holder H1 is stuck closed')
      h2_failed: notify_shift_lead('Holder HD103 does not release')
      h3_failed: notify_shift_lead('Holder HD101 does not release')
      s1_failed: notify_shift_lead('Switch W1 is stuck')
  robot_handover:
    functions:
    - name: transport_robot_request
      description: This call would request a transport robot to pick up a workpiece from the station.
      effect:
        type: robot_request
        module: robot
    events:
    - id: robot_request_sent
      trigger:
        kind: outcome
        function: transport_robot_request
        outcome: sent
      source: Operator
      text: A request was sent to the robot to pick up and transport the workpiece.
    - id: robot_request_failed
      trigger:
        kind: outcome
        function: transport_robot_request
        outcome: failed
      text: The request fails to be sent to the robot.
    expected_reactions:
      robot_request_failed: notify_shift_lead('Request to the robot not sent')
modules:
  storage_station:
    name: Stock Workstation
    role: responsible for storing workpieces on its shelves, retrieving requested workpieces onto carriers, importing arriving
      workpieces into storage and managing material transport on conveyors within the Stock Workstation
    capabilities:
    - retrieve a '<workpiece>' from the stock workstation
    - import a '<workpiece>' into the stock workstation
    use:
    - common
    - transfer_line
    origin:
    - 0.0
    - 0.0
    components:
    - kind: conveyor
      id: belt_a
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      feeds: inspection_station.belt_d
      description: Conveyor belt_a connects to Conveyor belt_d at one end. Conveyor belt_a connects to an export verification
        point at Holder H1 in between and to the exit point of the stock workstation towards the Quality Workstation at the
        other end.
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
          holder: HD103
      pick_time: 2.0
      place_time: 1.0
      reset_time: 2.0
      description: A robot arm moves workpieces between the shelves and the carrier held at Holder HD103.
    functions:
    - name: lookup_inventory_part_position
      description: This function is used to find the shelf position of a workpiece in the storage.
      params:
      - name: description
        type: string
        description: Description of the requested workpiece, e.g. 'white plastic cylinder'.
      examples:
      - lookup_inventory_part_position('white plastic cylinder')
      effect:
        type: query_inventory
        component: shelves
    - name: query_free_storage_shelf
      description: This function is used to find a free storage shelf.
      effect:
        type: query_free_shelf
        component: shelves
    - name: gripper_picker_grab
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
      - gripper_picker_grab('A_13')
      - gripper_picker_grab('carrier')
      effect:
        type: arm_pick
        component: arm
    - name: robot_arm_place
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
      - robot_arm_place('carrier')
      - robot_arm_place('A_13')
      effect:
        type: arm_place
        component: arm
    - name: gripper_picker_park
      description: This function is used to move the robot arm back to its initial position.
      effect:
        type: arm_reset
        component: arm
    - name: RFID_confirm_part_info
      description: This function is used to read the RFID tag of the workpiece on the carrier at Holder HD103 and verify it
        against the task.
      effect:
        type: rfid_verify
        component: ID11
    - name: import_confirm
      description: This function is used to read the RFID tag of an arriving workpiece and verify it against the description
        of the import task.
      params:
      - name: description
        type: string
        description: Description of the workpiece to import, e.g. 'red plastic cylinder'.
      examples:
      - import_confirm('red plastic cylinder')
      effect:
        type: rfid_verify
        component: ID11
    - name: export_verify
      description: This function is used to verify that the workpiece at Holder H1 may leave the stock workstation.
      effect:
        type: export_verify
        component: ID11
    events:
    - id: inventory_found
      trigger:
        kind: outcome
        function: lookup_inventory_part_position
        outcome: found
      text: The '{{ data.description }}' is located at shelf '{{ data.position }}'.
    - id: inventory_missing
      trigger:
        kind: outcome
        function: lookup_inventory_part_position
        outcome: not_found
      text: No '{{ data.description }}' is available in the stock workstation.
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
        function: gripper_picker_grab
        outcome: started
      text: Robot arm has started picking the workpiece from position {{ data.position }}.
    - id: pick_finished
      trigger:
        kind: outcome
        function: gripper_picker_grab
        outcome: finished
      text: The arm has finished picking the workpiece from position {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: gripper_picker_grab
        outcome: failed
      text: Robot arm encountered an exception while picking the workpiece from position {{ data.position }}.
    - id: place_finished
      trigger:
        kind: outcome
        function: robot_arm_place
        outcome: finished
      text: Robot arm has successfully completed placing the workpiece onto position '{{ data.position }}'.
    - id: place_failed
      trigger:
        kind: outcome
        function: robot_arm_place
        outcome: failed
      text: Robot arm encountered an exception while placing the workpiece onto position '{{ data.position }}'.
    - id: reset_finished
      trigger:
        kind: outcome
        function: gripper_picker_park
        outcome: finished
      text: The arm has finished the reset process.
    - id: rfid_verified
      trigger:
        kind: outcome
        component: ID11
        outcome: verified
      text: ID11 reads the RFID tag of the workpiece, information of the workpiece is verified.
    - id: rfid_failed
      trigger:
        kind: outcome
        component: ID11
        outcome: failed
      text: ID11 fails to read the RFID tag of the workpiece.
    - id: export_verified
      trigger:
        kind: outcome
        function: export_verify
        outcome: verified
      text: This workpiece is verified to export from the stock workstation.
    - id: export_rejected
      trigger:
        kind: outcome
        function: export_verify
        outcome: not_verified
      text: This workpiece is not verified to export from the stock workstation.
    interlocks:
    - id: arm_moving
      text: the robot arm is still moving
      blocks:
      - gripper_picker_grab
      - robot_arm_place
      - gripper_picker_park
      on_calls:
      - gripper_picker_grab
      - robot_arm_place
      - gripper_picker_park
      until:
      - pick_finished
      - pick_failed
      - place_finished
      - place_failed
      - reset_finished
      timeout_s: 30
    expected_reactions:
      inventory_missing: notify_shift_lead('Requested workpiece {{ data.description }} is not in storage')
      no_free_shelf: notify_shift_lead('No free storage shelf')
      pick_failed: notify_shift_lead('Robot arm pick error')
      place_failed: notify_shift_lead('Robot arm place error')
      rfid_failed: notify_shift_lead('RFID reader ID11 cannot read the tag')
    sop:
    - name: retrieval
      done:
      - bg27_off
      title: Retrieval task (a carrier arrives empty and leaves with the workpiece)
      steps:
      - when: bg56_on
        do: move_belt_1('forward', 13)
        text: When the sensor PX21 detects the carrier at the infeed of conveyor belt_d, run it on conveyor belt_d for 13
          seconds to the holder HD103.
      - when: bg51_on
        do: lookup_inventory_part_position('{{ task.workpiece }}')
        text: When the sensor PX28 detects the carrier at the holder HD103, query the position of the requested workpiece
          in the inventory.
      - when: inventory_found
        do: gripper_picker_grab('{{ data.position }}')
        text: After the position of the workpiece is known, let the robot arm pick the workpiece from that position.
      - when: pick_finished
        do: robot_arm_place('carrier')
        text: If the picking is complete, let the robot arm place the workpiece onto the carrier.
      - when: place_finished
        do: gripper_picker_park()
        text: When the placing is complete, reset the robot arm.
      - when: reset_finished
        do: RFID_confirm_part_info()
        text: When the reset is complete, verify the workpiece information with the RFID reader ID11.
      - when: rfid_verified
        do: move_belt_1('forward', 8)
        text: After the workpiece information is verified, transport the workpiece on conveyor belt_d for 8 seconds.
      - when: c1_started
        do: open_HD103()
        text: When conveyor belt_d starts running, release the holder HD103.
      - when: bg57_on
        do: move_belt_1('forward', 2)
        text: When the sensor PX26 reports the workpiece at the outlet of conveyor belt_d, transport it on conveyor belt_d
          for 2 seconds.
      - when: bg26_on
        do: conveyor_2_run('forward', 13)
        text: When the sensor PX24 detects the workpiece at the infeed of conveyor belt_a, carry it on conveyor belt_a for
          13 seconds.
      - when: bg21_on
        do: export_verify()
        text: When the workpiece arrives at the holder H1 (BG21), verify that it may be exported.
      - when: export_verified
        do: conveyor_2_run('forward', 8)
        text: When the workpiece is verified to export, carry it on conveyor belt_a for 8 seconds.
      - when: c2_started
        do: open_H1()
        text: When conveyor belt_a starts running, open the holder H1.
      - when: export_rejected
        do: notify_shift_lead('Workpiece not cleared for export')
        text: As soon as the workpiece is not verified to export, alert the supervisor.
      - when: bg27_on
        do: conveyor_2_run('forward', 2)
        text: Once the sensor PX22 detects the workpiece at the outlet of conveyor belt_a, transport it on conveyor belt_a
          for 2 seconds.
    - name: import
      done:
      - reset_finished
      title: Import task (a workpiece arrives to be stored)
      steps:
      - when: bg56_on
        do: move_belt_1('forward', 13)
        text: As soon as the sensor PX21 detects the workpiece at the infeed of conveyor belt_d, transport it on conveyor
          belt_d for 13 seconds to the holder HD103.
      - when: bg51_on
        do: import_confirm('{{ task.workpiece }}')
        text: When the sensor PX28 detects the workpiece at the holder HD103, verify the workpiece against the import task.
      - when: rfid_verified
        do: query_free_storage_shelf()
        text: When the workpiece is verified, query a free storage shelf.
      - when: free_shelf
        do: gripper_picker_grab('carrier')
        text: Once a free shelf is known, let the robot arm pick the workpiece from the carrier.
      - when: pick_finished
        do: robot_arm_place('{{ memory.free_shelf.position }}')
        text: If the picking is complete, let the robot arm place the workpiece onto the free shelf.
      - when: place_finished
        do: gripper_picker_park()
        text: When the placing is complete, reset the robot arm.
  inspection_station:
    name: Quality Workstation
    role: responsible for the quality inspection of workpieces coming from a Stock Workstation and managing material transport
      on conveyors within the Quality Workstation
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
      id: belt_d
      start:
      - 0.0
      - 0.0
      end:
      - 0.8
      - 0.0
      speed: 0.1
      feeds: belt_a
      description: Conveyor belt_d connects to the exit point of a stock workstation at one end. Conveyor belt_d connects
        to an inspection point in between. Conveyor belt_d connects to Conveyor belt_a at the other end.
    - kind: conveyor
      id: belt_a
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      description: Conveyor belt_a connects to the Conveyor belt_d at one end. Conveyor belt_a connects to an export verification
        point in between. Conveyor belt_a connects to Conveyor belt_b in between. Conveyor belt_a connects to Conveyor C3
        in between. Conveyor belt_a connects to the entrance point of a stock workstation at the other end.
    - kind: proximity_sensor
      id: PX21
      conveyor: belt_d
      at: 0.03
      description: PX21 is a proximity sensor located at one end of the Conveyor belt_d; it can detect the presence of a workpiece
        near the exit point of a stock workstation.
    - kind: proximity_sensor
      id: PX22
      conveyor: belt_a
      at: 0.87
      description: PX22 is a proximity sensor located at one end of the Conveyor belt_a; it can detect the presence of a workpiece
        near the entrance point of a stock workstation.
    - kind: process_machine
      id: inspector
      process: inspection
      holder: HD103
      position:
      - 0.4
      - 0.15
      duration: 4.0
      description: An inspection unit checks the workpiece held at Holder HD103 of the inspection point.
    functions:
    - name: RFID_read_workpiece_info
      description: The function is called to gather data about the workpiece.
      effect:
        type: rfid_read
        component: ID11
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
        function: RFID_read_workpiece_info
        outcome: read
      text: 'The information of the workpiece is retrieved: {{ data.info }}'
    - id: info_failed
      trigger:
        kind: outcome
        function: RFID_read_workpiece_info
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
      info_failed: notify_shift_lead('RFID reader ID11 cannot read the tag')
      inspection_failed: notify_shift_lead('Inspection failure')
    sop:
    - name: inspection
      done:
      - robot.loaded
      title: Inspection task
      steps:
      - when: bg56_on
        do: move_belt_1('forward', 13)
        text: When the sensor PX21 sees the workpiece at the infeed of conveyor belt_d, carry the workpiece on conveyor belt_d
          for 13 seconds to the inspection point.
      - when: bg51_on
        do: RFID_read_workpiece_info()
        text: Once the sensor PX28 reports the workpiece, read the workpiece information.
      - when: info_retrieved
        do: request_inspection_service('{{ data.info }}')
        text: As soon as the workpiece information is successfully retrieved, request the inspection service.
      - when: inspection_checked
        do: move_belt_1('forward', 8)
        text: Once the inspection service is successfully completed, move the workpiece on conveyor belt_d for 8 seconds.
      - when: c1_started
        do: open_HD103()
        text: When conveyor belt_d starts running, open the holder HD103.
      - when: bg57_on
        do: move_belt_1('forward', 2)
        text: As soon as the sensor PX26 detects the workpiece at the end of conveyor belt_d, transport the workpiece on conveyor
          belt_d for 2 seconds.
      - when: bg26_on
        do: conveyor_2_run('forward', 13)
        text: When the sensor PX24 detects the workpiece at the end of conveyor belt_a, carry the workpiece on conveyor belt_a
          for 13 seconds.
      - when: bg21_on
        do: transport_robot_request()
        text: When the workpiece arrives at sensor BG21, request a transport robot to pick up the workpiece.
      - when: robot.docked_station
        do: set_switch('branch')
        text: As soon as the transport robot has docked with the Quality Workstation, actuate the switch to branch and direct
          the path to conveyor belt_b.
      - when: s1_divert
        do: conveyor_2_run('forward', 8)
        text: After the switch is set to divert the workpiece, transport the workpiece on conveyor belt_a for 8 seconds.
      - when: c2_started
        do: open_H1()
        text: When conveyor belt_a begins to run, lower the holder H1.
      - when: bg21_off
        do: move_belt_4('forward', 8)
        text: When the sensor BG21 no longer detects the workpiece, start conveyor belt_b for 8 seconds.
  cnc_station:
    name: Milling Workstation
    role: responsible for machining workpieces (drilling and milling) according to the task's parameters and managing material
      transport on conveyors within the Milling Workstation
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
      holder: H1
      position:
      - 1.25
      - 0.2
      duration: 12.0
      description: A CNC machine next to Holder H1 drills or mills the workpiece loaded into it.
    functions:
    - name: workpiece_check_cnc
      description: This function is used to check that the workpiece at Holder HD103 matches the CNC task.
      effect:
        type: machine_check
        component: cnc
    - name: CNC_status_test
      description: This function is used to check that the CNC machine is ready for machining work.
      effect:
        type: machine_status
        component: cnc
    - name: load_part
      description: This function is used to load the workpiece at Holder H1 into the CNC machine.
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
    - name: drop_off_part
      description: This function is used to unload the workpiece out of the CNC machine back onto Holder H1.
      effect:
        type: machine_unload
        component: cnc
    events:
    - id: cnc_verified
      trigger:
        kind: outcome
        function: workpiece_check_cnc
        outcome: verified
      text: This workpiece is verified for further processing.
    - id: cnc_not_verified
      trigger:
        kind: outcome
        function: workpiece_check_cnc
        outcome: not_verified
      text: This workpiece is not verified for further processing.
    - id: cnc_ready
      trigger:
        kind: outcome
        function: CNC_status_test
        outcome: ready
      text: The Milling Workstation is ready for machining work.
    - id: cnc_not_ready
      trigger:
        kind: outcome
        function: CNC_status_test
        outcome: not_ready
      text: The Milling Workstation is not ready for machining work.
    - id: cnc_loaded
      trigger:
        kind: outcome
        function: load_part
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
        function: drop_off_part
        outcome: unloaded
      text: The workpiece is unloaded out of CNC machine.
    interlocks:
    - id: cnc_running
      text: the CNC machine is processing
      blocks:
      - load_part
      - move_CNC
      - drop_off_part
      on_calls:
      - move_CNC
      until:
      - cnc_finished
      - cnc_failed
      timeout_s: 300
    expected_reactions:
      cnc_not_verified: notify_shift_lead('Workpiece not verified for CNC')
      cnc_not_ready: notify_shift_lead('Milling Workstation not available')
      cnc_failed: notify_shift_lead('CNC processing failure')
    sop:
    - name: machining
      done:
      - robot.loaded
      title: Machining task
      steps:
      - when: bg56_on
        do: move_belt_1('forward', 13)
        text: When the sensor PX21 detects the workpiece at the infeed of conveyor belt_d, transport it on conveyor belt_d
          for 13 seconds to the holder HD103.
      - when: bg51_on
        do: workpiece_check_cnc()
        text: After the sensor PX28 detects the workpiece, check the workpiece for the CNC task.
      - when: cnc_verified
        do: CNC_status_test()
        text: When the workpiece is accepted for processing, verify the state of the CNC machine.
      - when: cnc_ready
        do: move_belt_1('forward', 8)
        text: When the Milling Workstation is ready, transport the workpiece on conveyor belt_d for 8 seconds.
      - when: c1_started
        do: open_HD103()
        text: When conveyor belt_d starts running, open the holder HD103.
      - when: bg57_on
        do: move_belt_1('forward', 2)
        text: When the sensor PX26 detects the workpiece at the outlet of conveyor belt_d, run it on conveyor belt_d for 2
          seconds.
      - when: bg26_on
        do: conveyor_2_run('forward', 13)
        text: When the sensor PX24 reports the workpiece at the infeed of conveyor belt_a, transport it on conveyor belt_a
          for 13 seconds.
      - when: bg21_on
        do: load_part()
        text: Once the workpiece arrives at sensor BG21, load it into the CNC machine.
      - when: cnc_loaded
        do: move_CNC(tool='{{ 'mill' if task.processing == 'Milling' else 'drill' }}', spindle_rpm={{ task.spindle_rpm }},
          cutting_depth={{ task.cutting_depth }}, cutting_length={{ task.cutting_length }})
        text: If the workpiece is loaded, run the CNC process with the task's parameters as keyword arguments (tool 'drill'
          for Drilling, 'mill' for Milling).
        reason: 'The workpiece is loaded and the task says {{ task.processing }}: run the CNC with tool ''{{ ''mill'' if task.processing
          == ''Milling'' else ''drill'' }}'' and the task''s parameters.'
      - when: cnc_finished
        do: drop_off_part()
        text: When the CNC processing is finished, unload the workpiece.
      - when: cnc_unloaded
        do: transport_robot_request()
        text: When the workpiece is unloaded, request a transport robot to pick up the workpiece.
      - when: robot.docked_station
        do: set_switch('branch')
        text: When the transport robot has docked with the Milling Workstation, actuate the switch to branch and direct the
          path to conveyor belt_b.
      - when: s1_divert
        do: conveyor_2_run('forward', 8)
        text: When the switch is set to divert the workpiece, transport the workpiece on conveyor belt_a for 8 seconds.
      - when: c2_started
        do: open_H1()
        text: If conveyor belt_a starts running, release the holder H1.
      - when: bg21_off
        do: move_belt_4('forward', 8)
        text: Once the sensor BG21 no longer reports the workpiece, start conveyor belt_b for 8 seconds.
  robot:
    name: Robot
    role: responsible for the mobile transport robot that carries workpieces between the stations and to the user, docking
      at a station's exit conveyor belt_b to load and at its entrance conveyor C3 to unload
    capabilities:
    - load the workpiece from <Stock Workstation|Quality Workstation|Milling Workstation> and transport it to <Stock Workstation|Quality
      Workstation|Milling Workstation|user>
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
      load_from: belt_b
      unload_to: C3
      description: A mobile transport robot that navigates between the stations, the user and its base, and loads or unloads
        one workpiece at a time.
    functions:
    - name: travel_to
      description: This function is used to let the robot navigate to a destination and dock there.
      params:
      - name: destination
        type: string
        enum:
        - Stock Workstation
        - Quality Workstation
        - Milling Workstation
        - user
        - base
        description: A station name, 'user' or 'base'.
      examples:
      - travel_to('Quality Workstation')
      - travel_to('user')
      effect:
        type: navigate
        component: robotino
    - name: load
      description: This function is used to load the workpiece from the docked station onto the robot.
      effect:
        type: robot_load
        component: robotino
    - name: unload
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
        function: travel_to
        outcome: started
      text: Robot starts navigating to {{ data.destination }}.
    - id: docked_empty
      trigger:
        kind: outcome
        function: travel_to
        outcome: docked
        where:
          loaded: false
      text: The robot has docked with {{ data.destination }}.
    - id: docked_loaded
      trigger:
        kind: outcome
        function: travel_to
        outcome: docked
        where:
          loaded: true
      text: Robot has docked with {{ data.destination }}.
    - id: docked_station
      trigger:
        kind: outcome
        function: travel_to
        outcome: docked
      scopes:
      - '{{ '''' if data.destination == ''user'' else data.destination }}'
      text: '{{ ''Robot'' if data.loaded else ''The robot'' }} has docked with {{ data.destination }}.'
    - id: navigation_failed
      trigger:
        kind: outcome
        function: travel_to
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
        function: unload
        outcome: unloaded
      text: The workpiece is unloaded.
    - id: unload_failed
      trigger:
        kind: outcome
        function: unload
        outcome: failed
      text: Robot fails to unload the workpiece.
    interlocks:
    - id: robot_moving
      text: the robot is still on its way
      blocks:
      - travel_to
      - load
      - unload
      on_calls:
      - travel_to
      until:
      - docked_empty
      - docked_loaded
      - navigation_failed
      timeout_s: 300
    - id: robot_handling
      text: the robot is still loading or unloading
      blocks:
      - travel_to
      - load
      - unload
      on_calls:
      - load
      - unload
      until:
      - loaded
      - load_failed
      - unloaded
      - unload_failed
      timeout_s: 60
    expected_reactions:
      navigation_failed: notify_shift_lead('Robot communication lost')
      load_failed: notify_shift_lead('Robot could not load the workpiece')
      unload_failed: notify_shift_lead('Robot could not unload the workpiece')
    sop:
    - name: transport
      done:
      - unloaded
      title: Transport task
      steps:
      - when: request_received
        do: travel_to('{{ data.station }}')
        text: Once a request is received from a station, navigate to the requesting station.
      - when: docked_empty
        do: load()
        text: When the robot has docked with the pick-up station, load the workpiece.
      - when: loaded
        do: travel_to('{{ task.destination }}')
        text: Once the workpiece is securely loaded, navigate to the destination of the task.
      - when: docked_loaded
        do: unload()
        text: When the robot has docked with the destination, put the workpiece down.
planning:
  plans_for: the automation modules and the transport robot
  rules:
  - A workpiece leaves the Stock Workstation on conveyors into the station next to it; between any other two stations, and
    to the user, the transport robot carries it.
  - 'Every robot transfer is its own task for the Robot: "load the workpiece from <station> and transport it to <station or
    user>".'
  - 'Use the exact task wording of the capabilities above, filling in the order''s details: <a|b> means one of a or b, <name>
    a value from the order.'
  - The MES checks the transfers against the plant's conveyor links and routes them itself.
task_patterns:
- (?P<_quote>['"])(?P<workpiece>(?:(?!(?P=_quote)).)+)(?P=_quote)
- '\bfrom (?:the )?(?P<origin>.+?)(?: and |,|\.$|$)'
- .*\bto (?:the )?(?P<destination>[^,]+?)\.?$
planning_examples: []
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
        - ^BG42 detects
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
