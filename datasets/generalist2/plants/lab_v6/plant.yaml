# Plant variant lab_v6 (shopfloor plant mutate); edits in variant.json.
plant:
  name: lab_v6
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
    - name: raise_alarm
      description: This function is used within automation systems to notify a human supervisor about specific issues or events
        that require attention.
      params:
      - name: reason
        type: string
        free_text: true
        description: Provides detailed information about specific issues.
      examples:
      - raise_alarm('Holder H2 failure')
      effect:
        type: alert
    - name: e_stop
      description: This function is used to halt all machine activity in an emergency.
      effect:
        type: emergency_stop
    - name: stand_by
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
        function: raise_alarm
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
      electrical_failure: raise_alarm('Electrical failure of the module')
      inactivity_timeout: raise_alarm('Inactivity timeout, no progress')
  transfer_line:
    description: Four time-driven conveyors with holders HD23-HD21, switch S1 and sensors.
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
      feeds: belt_c
      description: Conveyor belt_d runs from the station's infeed to the processing point at Holder H2 in between and connects
        to Conveyor belt_c at the other end.
    - kind: conveyor
      id: belt_c
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      description: Conveyor belt_c connects to Conveyor belt_d at one end. Conveyor belt_c connects to an export verification
        point at Holder HD23 in between, to Conveyor belt_a through Switch S1 and to Conveyor belt_b in between.
    - kind: conveyor
      id: belt_b
      start:
      - 1.0
      - 0.45
      end:
      - 1.0
      - 0.05
      speed: 0.1
      feeds: belt_c
      feeds_at: 0.15
      description: Conveyor belt_b connects to the entrance of the station, where the transport robot unloads, at one end.
        Conveyor belt_b connects to Conveyor belt_c at the other end.
    - kind: conveyor
      id: belt_a
      start:
      - 1.35
      - -0.05
      end:
      - 1.35
      - -0.45
      speed: 0.1
      description: Conveyor belt_a connects to Conveyor belt_c at one end and to the exit of the station, where the transport
        robot loads, at the other end.
    - kind: proximity_sensor
      id: S1060
      conveyor: belt_d
      at: 0.03
      description: S1060 is a proximity sensor located at the infeed end of the Conveyor belt_d; it can detect the presence
        of a workpiece or a carrier.
    - kind: proximity_sensor
      id: S1040
      conveyor: belt_d
      at: 0.4
      description: S1040 is a proximity sensor located in the middle of the Conveyor belt_d at the Holder H2; it can detect
        the presence of a workpiece or a carrier.
    - kind: rfid_reader
      id: tag_reader_101
      conveyor: belt_d
      at: 0.4
      description: tag_reader_101 is an RFID sensor located in the middle of the Conveyor belt_d at Holder H2; it can read
        the workpiece information.
    - kind: proximity_sensor
      id: S1020
      conveyor: belt_d
      at: 0.77
      description: S1020 is a proximity sensor located at the outlet end of the Conveyor belt_d; it can detect the presence
        of a workpiece.
    - kind: proximity_sensor
      id: S1030
      conveyor: belt_c
      at: 0.03
      description: S1030 is a proximity sensor located at the infeed end of the Conveyor belt_c; it can detect the presence
        of a workpiece.
    - kind: proximity_sensor
      id: S1050
      conveyor: belt_c
      at: 0.4
      description: S1050 is a proximity sensor located in the middle of the Conveyor belt_c; it can detect the presence of
        a workpiece before Holder HD23 of the export verification point.
    - kind: proximity_sensor
      id: BG27
      conveyor: belt_c
      at: 0.87
      description: BG27 is a proximity sensor located at the outlet end of the Conveyor belt_c; it can detect the presence
        of a workpiece.
    - kind: proximity_sensor
      id: S1010
      conveyor: belt_b
      at: 0.3
      description: S1010 is a proximity sensor located in the middle of the Conveyor belt_b; it can detect the presence of
        a workpiece before Holder HD21.
    - kind: proximity_sensor
      id: S1080
      conveyor: belt_a
      at: 0.2
      description: S1080 is a proximity sensor located in the middle of the Conveyor belt_a; it can detect the presence of
        a workpiece.
    - kind: holder
      id: HD23
      conveyor: belt_c
      at: 0.4
      release_time: 3.0
      description: HD23 is a holder located in the middle of the Conveyor belt_c; Holder HD23 can hold the workpiece in position,
        preparing it for export. Holder HD23 is normally at holding position.
    - kind: holder
      id: H2
      conveyor: belt_d
      at: 0.4
      release_time: 3.0
      description: H2 is a holder located in the middle of the Conveyor belt_d; Holder H2 can hold the workpiece in position,
        fixing it at the processing point. Holder H2 is normally at holding position.
    - kind: holder
      id: HD21
      conveyor: belt_b
      at: 0.3
      release_time: 3.0
      description: HD21 is a holder located in the middle of the Conveyor belt_b; Holder HD21 can hold the workpiece in position.
        Holder HD21 is normally at holding position.
    - kind: switch
      id: S1
      conveyor: belt_c
      at: 0.5
      divert_to: belt_a
      diverting:
      - push
      passing:
      - pass
      description: S1 is a switch located in the middle of the Conveyor belt_c and after the Holder HD23; Switch S1 can divert
        the workpiece path from Conveyor belt_c to Conveyor belt_a if actuated.
    functions:
    - name: conveyor_1_run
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
      - conveyor_1_run('forward', 13)
      - conveyor_1_run('forward', 2)
      - conveyor_1_run('reverse', 2)
      effect:
        type: conveyor_run
        component: belt_d
    - name: conveyor_2_run
      description: This function is used to start Conveyor belt_c and run it for a specified duration in a specified direction.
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
        component: belt_c
    - name: move_line_3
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
      - move_line_3('forward', 8)
      - move_line_3('forward', 2)
      effect:
        type: conveyor_run
        component: belt_b
    - name: move_line_4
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
      - move_line_4('forward', 8)
      effect:
        type: conveyor_run
        component: belt_a
    - name: release_HD23
      description: This function is used to disengage Holder HD23 for 3 seconds, thereby releasing the workpiece held in position.
      effect:
        type: holder_release
        component: HD23
    - name: release_H2
      description: This function is used to disengage Holder H2 for 3 seconds, thereby releasing the workpiece held in position.
      effect:
        type: holder_release
        component: H2
    - name: release_holder_HD21
      description: This function is used to disengage Holder HD21 for 3 seconds, thereby releasing the workpiece held in position.
      effect:
        type: holder_release
        component: HD21
    - name: actuate_diverter
      description: This function commands a switch mechanism that determines whether the workpiece continues on its current
        path on Conveyor belt_c or is diverted to Conveyor belt_a.
      params:
      - name: action
        type: string
        enum:
        - push
        - pass
        description: '"push" to redirect the workpiece to Conveyor belt_a, or "pass" to allow it to remain on Conveyor belt_c.'
      examples:
      - actuate_diverter('push')
      effect:
        type: switch_set
        component: S1
    events:
    - id: bg56_on
      trigger:
        kind: rising
        component: S1060
      text: S1060 sees a {{ object }} at the infeed of conveyor belt_d.
    - id: bg56_off
      trigger:
        kind: falling
        component: S1060
      text: A {{ object }} passes S1060.
    - id: bg51_on
      trigger:
        kind: rising
        component: S1040
      text: S1040 reports a {{ object }} at the holder H2 on conveyor belt_d.
    - id: bg51_off
      trigger:
        kind: falling
        component: S1040
      text: A {{ object }} passes S1040.
    - id: bg57_on
      trigger:
        kind: rising
        component: S1020
      text: S1020 detects a {{ object }} at the outlet of conveyor belt_d.
    - id: bg57_off
      trigger:
        kind: falling
        component: S1020
      text: A {{ object }} has passed S1020.
    - id: bg26_on
      trigger:
        kind: rising
        component: S1030
      text: S1030 detects a {{ object }} at the infeed of the conveyor belt_c.
    - id: bg26_off
      trigger:
        kind: falling
        component: S1030
      text: A {{ object }} passes S1030.
    - id: bg21_on
      trigger:
        kind: rising
        component: S1050
      text: S1050 detects a {{ object }} at the Holder HD23 on conveyor belt_c.
    - id: bg21_off
      trigger:
        kind: falling
        component: S1050
      text: A {{ object }} passes S1050.
    - id: bg27_on
      trigger:
        kind: rising
        component: BG27
      text: BG27 registers a {{ object }} at the outlet of the conveyor belt_c.
    - id: bg27_off
      trigger:
        kind: falling
        component: BG27
      text: A {{ object }} leaves BG27.
    - id: bg41_on
      trigger:
        kind: rising
        component: S1010
      text: S1010 registers a {{ object }} at the holder HD21.
    - id: bg41_off
      trigger:
        kind: falling
        component: S1010
      text: A {{ object }} has passed S1010.
    - id: bg42_on
      trigger:
        kind: rising
        component: S1080
      text: S1080 detects a {{ object }} on conveyor belt_a.
    - id: bg42_off
      trigger:
        kind: falling
        component: S1080
      text: A {{ object }} passes S1080.
    - id: c1_started
      trigger:
        kind: outcome
        component: belt_d
        outcome: started
      source: Operator
      text: Conveyor belt_d is running for {{ data.time }} seconds.
    - id: c2_started
      trigger:
        kind: outcome
        component: belt_c
        outcome: started
      source: Operator
      text: Conveyor belt_c runs for {{ data.time }} seconds.
    - id: c3_started
      trigger:
        kind: outcome
        component: belt_b
        outcome: started
      source: Operator
      text: Conveyor belt_b starts running for {{ data.time }} seconds.
    - id: c4_started
      trigger:
        kind: outcome
        component: belt_a
        outcome: started
      source: Operator
      text: Conveyor belt_a starts running for {{ data.time }} seconds.
    - id: c1_failed
      trigger:
        kind: outcome
        component: belt_d
        outcome: failed
      text: Conveyor belt_d cannot move {{ data.direction }}.
    - id: c2_failed
      trigger:
        kind: outcome
        component: belt_c
        outcome: failed
      text: Conveyor belt_c fails to move {{ data.direction }}.
    - id: c3_failed
      trigger:
        kind: outcome
        component: belt_b
        outcome: failed
      text: Conveyor belt_b cannot move {{ data.direction }}.
    - id: c4_failed
      trigger:
        kind: outcome
        component: belt_a
        outcome: failed
      text: Conveyor belt_a fails to move {{ data.direction }}.
    - id: h1_released
      trigger:
        kind: outcome
        component: HD23
        outcome: released
      text: Holder HD23 is released.
    - id: h1_raised
      trigger:
        kind: outcome
        component: HD23
        outcome: raised
      text: Holder HD23 holds again.
    - id: h1_failed
      trigger:
        kind: outcome
        component: HD23
        outcome: failed
      text: Holder HD23 fails to be released.
    - id: h2_released
      trigger:
        kind: outcome
        component: H2
        outcome: released
      text: Holder H2 is released.
    - id: h2_raised
      trigger:
        kind: outcome
        component: H2
        outcome: raised
      text: Holder H2 is raised.
    - id: h2_failed
      trigger:
        kind: outcome
        component: H2
        outcome: failed
      text: Holder H2 fails to be released.
    - id: h3_released
      trigger:
        kind: outcome
        component: HD21
        outcome: released
      text: Holder HD21 is released.
    - id: h3_raised
      trigger:
        kind: outcome
        component: HD21
        outcome: raised
      text: Holder HD21 holds again.
    - id: h3_failed
      trigger:
        kind: outcome
        component: HD21
        outcome: failed
      text: Holder HD21 is stuck.
    - id: s1_divert
      trigger:
        kind: outcome
        component: S1
        outcome: set
        where:
          action: push
      text: Switch is set to divert the workpieces.
    - id: s1_continue
      trigger:
        kind: outcome
        component: S1
        outcome: set
        where:
          action: pass
      text: Switch is set to let the workpieces continue.
    - id: s1_failed
      trigger:
        kind: outcome
        component: S1
        outcome: failed
      text: Switch fails to divert.
    expected_reactions:
      c1_failed: raise_alarm('Conveyor belt_d does not move')
      c2_failed: raise_alarm('Conveyor belt_c fails to move')
      c3_failed: raise_alarm('Conveyor belt_b does not move')
      c4_failed: raise_alarm('Conveyor belt_a does not move')
      h1_failed: raise_alarm('Holder HD23 does not release')
      h2_failed: raise_alarm('Holder H2 is stuck closed')
      h3_failed: raise_alarm('Holder HD21 is stuck closed')
      s1_failed: raise_alarm('Switch S1 does not divert')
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
      robot_request_failed: raise_alarm('Request to the robot not sent')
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
      id: belt_c
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      feeds: inspection_station.belt_d
      description: Conveyor belt_c connects to Conveyor belt_d at one end. Conveyor belt_c connects to an export verification
        point at Holder HD23 in between and to the exit point of the storage station towards the Testing Workstation at the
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
          holder: H2
      pick_time: 2.0
      place_time: 1.0
      reset_time: 2.0
      description: A robot arm moves workpieces between the shelves and the carrier held at Holder H2.
    functions:
    - name: find_inventory_part_position
      description: This function is used to find the shelf position of a workpiece in the storage.
      params:
      - name: description
        type: string
        description: Description of the requested workpiece, e.g. 'white plastic cylinder'.
      examples:
      - find_inventory_part_position('white plastic cylinder')
      effect:
        type: query_inventory
        component: shelves
    - name: query_free_storage_shelf
      description: This function is used to find a free storage shelf.
      effect:
        type: query_free_shelf
        component: shelves
    - name: gripper_arm_take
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
      - gripper_arm_take('A_13')
      - gripper_arm_take('carrier')
      effect:
        type: arm_pick
        component: arm
    - name: gripper_arm_set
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
      - gripper_arm_set('carrier')
      - gripper_arm_set('A_13')
      effect:
        type: arm_place
        component: arm
    - name: gripper_arm_reset
      description: This function is used to move the robot arm back to its initial position.
      effect:
        type: arm_reset
        component: arm
    - name: RFID_verify_workpiece_info
      description: This function is used to read the RFID tag of the workpiece on the carrier at Holder H2 and verify it against
        the task.
      effect:
        type: rfid_verify
        component: tag_reader_101
    - name: import_verify
      description: This function is used to read the RFID tag of an arriving workpiece and verify it against the description
        of the import task.
      params:
      - name: description
        type: string
        description: Description of the workpiece to import, e.g. 'red plastic cylinder'.
      examples:
      - import_verify('red plastic cylinder')
      effect:
        type: rfid_verify
        component: tag_reader_101
    - name: export_verify
      description: This function is used to verify that the workpiece at Holder HD23 may leave the storage station.
      effect:
        type: export_verify
        component: tag_reader_101
    events:
    - id: inventory_found
      trigger:
        kind: outcome
        function: find_inventory_part_position
        outcome: found
      text: The '{{ data.description }}' is located at shelf '{{ data.position }}'.
    - id: inventory_missing
      trigger:
        kind: outcome
        function: find_inventory_part_position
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
        function: gripper_arm_take
        outcome: started
      text: Robot arm has started picking the workpiece from position {{ data.position }}.
    - id: pick_finished
      trigger:
        kind: outcome
        function: gripper_arm_take
        outcome: finished
      text: The robot arm has completed picking the workpiece from position {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: gripper_arm_take
        outcome: failed
      text: Robot arm encountered an exception while picking the workpiece from position {{ data.position }}.
    - id: place_finished
      trigger:
        kind: outcome
        function: gripper_arm_set
        outcome: finished
      text: The robot arm has completed placing the workpiece onto position '{{ data.position }}'.
    - id: place_failed
      trigger:
        kind: outcome
        function: gripper_arm_set
        outcome: failed
      text: Robot arm encountered an exception while placing the workpiece onto position '{{ data.position }}'.
    - id: reset_finished
      trigger:
        kind: outcome
        function: gripper_arm_reset
        outcome: finished
      text: The arm has finished the reset process.
    - id: rfid_verified
      trigger:
        kind: outcome
        component: tag_reader_101
        outcome: verified
      text: tag_reader_101 reads the RFID tag of the workpiece, information of the workpiece is verified.
    - id: rfid_failed
      trigger:
        kind: outcome
        component: tag_reader_101
        outcome: failed
      text: tag_reader_101 fails to read the RFID tag of the workpiece.
    - id: export_verified
      trigger:
        kind: outcome
        function: export_verify
        outcome: verified
      text: This workpiece is verified to export from the storage station.
    - id: export_rejected
      trigger:
        kind: outcome
        function: export_verify
        outcome: not_verified
      text: This workpiece is not verified to export from the storage station.
    interlocks:
    - id: arm_moving
      text: the robot arm is still moving
      blocks:
      - gripper_arm_take
      - gripper_arm_set
      - gripper_arm_reset
      on_calls:
      - gripper_arm_take
      - gripper_arm_set
      - gripper_arm_reset
      until:
      - pick_finished
      - pick_failed
      - place_finished
      - place_failed
      - reset_finished
      timeout_s: 30
    expected_reactions:
      inventory_missing: raise_alarm('Requested workpiece {{ data.description }} is not in storage')
      no_free_shelf: raise_alarm('No free storage shelf')
      pick_failed: raise_alarm('Robot arm pick error')
      place_failed: raise_alarm('Robot arm place error')
      rfid_failed: raise_alarm('RFID reader tag_reader_101 cannot read the tag')
    sop:
    - name: retrieval
      done:
      - bg27_off
      title: Retrieval task (a carrier arrives empty and leaves with the workpiece)
      steps:
      - when: bg56_on
        do: conveyor_1_run('forward', 13)
        text: When the sensor S1060 detects the carrier at the infeed of conveyor belt_d, transport it on conveyor belt_d
          for 13 seconds to the holder H2.
      - when: bg51_on
        do: find_inventory_part_position('{{ task.workpiece }}')
        text: When the sensor S1040 detects the carrier at the holder H2, query the position of the requested workpiece in
          the inventory.
      - when: inventory_found
        do: gripper_arm_take('{{ data.position }}')
        text: As soon as the position of the workpiece is known, let the robot arm pick the workpiece from that position.
      - when: pick_finished
        do: gripper_arm_set('carrier')
        text: When the picking is complete, let the robot arm place the workpiece onto the carrier.
      - when: place_finished
        do: gripper_arm_reset()
        text: Once the placing is complete, reset the robot arm.
      - when: reset_finished
        do: RFID_verify_workpiece_info()
        text: If the reset is complete, verify the workpiece information with the RFID reader tag_reader_101.
      - when: rfid_verified
        do: conveyor_1_run('forward', 8)
        text: If the workpiece information is verified, move the workpiece on conveyor belt_d for 8 seconds.
      - when: c1_started
        do: release_H2()
        text: If conveyor belt_d starts running, lower the holder H2.
      - when: bg57_on
        do: conveyor_1_run('forward', 2)
        text: When the sensor S1020 reports the workpiece at the outlet of conveyor belt_d, run it on conveyor belt_d for
          2 seconds.
      - when: bg26_on
        do: conveyor_2_run('forward', 13)
        text: Once the sensor S1030 detects the workpiece at the infeed of conveyor belt_c, carry it on conveyor belt_c for
          13 seconds.
      - when: bg21_on
        do: export_verify()
        text: When the workpiece arrives at the holder HD23 (S1050), verify that it may be exported.
      - when: export_verified
        do: conveyor_2_run('forward', 8)
        text: When the workpiece is verified to export, move it on conveyor belt_c for 8 seconds.
      - when: c2_started
        do: release_HD23()
        text: When conveyor belt_c begins to run, open the holder HD23.
      - when: export_rejected
        do: raise_alarm('Workpiece not cleared for export')
        text: When the workpiece is not verified to export, alert the supervisor.
      - when: bg27_on
        do: conveyor_2_run('forward', 2)
        text: When the sensor BG27 detects the workpiece at the outlet of conveyor belt_c, move it on conveyor belt_c for
          2 seconds.
    - name: import
      done:
      - reset_finished
      title: Import task (a workpiece arrives to be stored)
      steps:
      - when: bg56_on
        do: conveyor_1_run('forward', 13)
        text: As soon as the sensor S1060 reports the workpiece at the infeed of conveyor belt_d, transport it on conveyor
          belt_d for 13 seconds to the holder H2.
      - when: bg51_on
        do: import_verify('{{ task.workpiece }}')
        text: If the sensor S1040 detects the workpiece at the holder H2, verify the workpiece against the import task.
      - when: rfid_verified
        do: query_free_storage_shelf()
        text: When the workpiece is verified, query a free storage shelf.
      - when: free_shelf
        do: gripper_arm_take('carrier')
        text: When a free shelf is known, let the robot arm pick the workpiece from the carrier.
      - when: pick_finished
        do: gripper_arm_set('{{ memory.free_shelf.position }}')
        text: As soon as the picking is complete, let the robot arm place the workpiece onto the free shelf.
      - when: place_finished
        do: gripper_arm_reset()
        text: As soon as the placing is complete, reset the robot arm.
  inspection_station:
    name: Testing Workstation
    role: responsible for the quality inspection of workpieces coming from a Storage Station and managing material transport
      on conveyors within the Testing Workstation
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
      feeds: belt_c
      description: Conveyor belt_d connects to the exit point of a storage station at one end. Conveyor belt_d connects to
        an inspection point in between. Conveyor belt_d connects to Conveyor belt_c at the other end.
    - kind: conveyor
      id: belt_c
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      description: Conveyor belt_c connects to the Conveyor belt_d at one end. Conveyor belt_c connects to an export verification
        point in between. Conveyor belt_c connects to Conveyor belt_a in between. Conveyor belt_c connects to Conveyor belt_b
        in between. Conveyor belt_c connects to the entrance point of a storage station at the other end.
    - kind: proximity_sensor
      id: S1060
      conveyor: belt_d
      at: 0.03
      description: S1060 is a proximity sensor located at one end of the Conveyor belt_d; it can detect the presence of a
        workpiece near the exit point of a storage station.
    - kind: proximity_sensor
      id: BG27
      conveyor: belt_c
      at: 0.87
      description: BG27 is a proximity sensor located at one end of the Conveyor belt_c; it can detect the presence of a workpiece
        near the entrance point of a storage station.
    - kind: process_machine
      id: inspector
      process: inspection
      holder: H2
      position:
      - 0.4
      - 0.15
      duration: 4.0
      description: An inspection unit checks the workpiece held at Holder H2 of the inspection point.
    functions:
    - name: RFID_read_part_info
      description: The function is called to gather data about the workpiece.
      effect:
        type: rfid_read
        component: tag_reader_101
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
        function: RFID_read_part_info
        outcome: read
      text: 'The information of the workpiece is retrieved: {{ data.info }}'
    - id: info_failed
      trigger:
        kind: outcome
        function: RFID_read_part_info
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
      info_failed: raise_alarm('RFID reader tag_reader_101 cannot read the tag')
      inspection_failed: raise_alarm('Inspection failure')
    sop:
    - name: inspection
      done:
      - robot.loaded
      title: Inspection task
      steps:
      - when: bg56_on
        do: conveyor_1_run('forward', 13)
        text: Once the sensor S1060 reports the workpiece at the infeed of conveyor belt_d, move the workpiece on conveyor
          belt_d for 13 seconds to the inspection point.
      - when: bg51_on
        do: RFID_read_part_info()
        text: When the sensor S1040 detects the workpiece, read the workpiece information.
      - when: info_retrieved
        do: request_inspection_service('{{ data.info }}')
        text: After the workpiece information is successfully retrieved, request the inspection service.
      - when: inspection_checked
        do: conveyor_1_run('forward', 8)
        text: When the inspection service is successfully completed, move the workpiece on conveyor belt_d for 8 seconds.
      - when: c1_started
        do: release_H2()
        text: Once conveyor belt_d starts running, release the holder H2.
      - when: bg57_on
        do: conveyor_1_run('forward', 2)
        text: When the sensor S1020 reports the workpiece at the end of conveyor belt_d, move the workpiece on conveyor belt_d
          for 2 seconds.
      - when: bg26_on
        do: conveyor_2_run('forward', 13)
        text: When the sensor S1030 detects the workpiece at the end of conveyor belt_c, move the workpiece on conveyor belt_c
          for 13 seconds.
      - when: bg21_on
        do: request_transport()
        text: When the workpiece arrives at sensor S1050, request a transport robot to pick up the workpiece.
      - when: robot.docked_station
        do: actuate_diverter('push')
        text: When the transport robot has docked with the Testing Workstation, actuate the switch to push and direct the
          path to conveyor belt_a.
      - when: s1_divert
        do: conveyor_2_run('forward', 8)
        text: After the switch is set to divert the workpiece, move the workpiece on conveyor belt_c for 8 seconds.
      - when: c2_started
        do: release_HD23()
        text: When conveyor belt_c starts running, release the holder HD23.
      - when: bg21_off
        do: move_line_4('forward', 8)
        text: After the sensor S1050 no longer reports the workpiece, start conveyor belt_a for 8 seconds.
  painting_station:
    name: Finishing Workstation
    role: responsible for painting workpieces delivered by the transport robot according to the task's colour and mode and
      managing material transport on conveyors within the Finishing Workstation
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
      id: belt_d
      start:
      - 0.0
      - 0.0
      end:
      - 0.8
      - 0.0
      speed: 0.1
      description: Conveyor belt_d connects to the outlet of Conveyor belt_c at one end. Conveyor belt_d connects to the painting
        point at Holder H2 in between. Conveyor belt_d connects to the infeed of the CNC Station at the other end.
    - kind: conveyor
      id: belt_c
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      feeds: belt_d
      description: Conveyor belt_c connects to Conveyor belt_d at one end. Conveyor belt_c connects to a verification point
        at Holder HD23 in between, to Conveyor belt_b in between and back to the infeed of Conveyor belt_d at the other end.
    - kind: process_machine
      id: painter
      process: painting
      holder: H2
      position:
      - 0.4
      - 0.15
      duration: 3.0
      load_time: 1.0
      description: A painting machine next to Holder H2 paints the workpiece loaded into it.
    functions:
    - name: part_verify_painting
      description: This function is used to check that the workpiece at Holder HD23 matches the painting task.
      effect:
        type: machine_check
        component: painter
    - name: painting_status_check
      description: This function is used to check that the painting machine is ready for painting work.
      effect:
        type: machine_status
        component: painter
    - name: fetch_part
      description: This function is used to load the workpiece at Holder H2 into the painting machine.
      effect:
        type: machine_load
        component: painter
    - name: drive_painting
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
      - drive_painting(color='red', mode='triangle')
      effect:
        type: machine_run
        component: painter
      stamps:
      - result: paint
        params:
        - color
        - mode
        colour: color
    - name: unload_part
      description: This function is used to unload the workpiece out of the painting machine back onto Holder H2.
      effect:
        type: machine_unload
        component: painter
    events:
    - id: paint_verified
      trigger:
        kind: outcome
        function: part_verify_painting
        outcome: verified
      text: This workpiece is verified for further processing.
    - id: paint_not_verified
      trigger:
        kind: outcome
        function: part_verify_painting
        outcome: not_verified
      text: This workpiece is not verified for further processing.
    - id: paint_ready
      trigger:
        kind: outcome
        function: painting_status_check
        outcome: ready
      text: The finishing workstation is ready for painting work.
    - id: paint_not_ready
      trigger:
        kind: outcome
        function: painting_status_check
        outcome: not_ready
      text: The finishing workstation is not ready for painting work.
    - id: paint_loaded
      trigger:
        kind: outcome
        function: fetch_part
        outcome: loaded
      text: The workpiece is loaded into the painting machine.
    - id: paint_started
      trigger:
        kind: outcome
        function: drive_painting
        outcome: started
      text: Painting process has started.
    - id: paint_finished
      trigger:
        kind: outcome
        function: drive_painting
        outcome: finished
      text: Painting process is finished.
    - id: paint_failed
      trigger:
        kind: outcome
        function: drive_painting
        outcome: failed
      text: Painting process has encountered unexpected events and stopped.
    - id: paint_unloaded
      trigger:
        kind: outcome
        function: unload_part
        outcome: unloaded
      text: The workpiece is unloaded out of painting machine.
    interlocks:
    - id: painting_running
      text: the painting machine is painting
      blocks:
      - fetch_part
      - drive_painting
      - unload_part
      on_calls:
      - drive_painting
      until:
      - paint_finished
      - paint_failed
      timeout_s: 300
    expected_reactions:
      paint_not_verified: raise_alarm('Workpiece not verified for painting')
      paint_not_ready: raise_alarm('Finishing Workstation not ready')
      paint_failed: raise_alarm('Painting breakdown')
    sop:
    - name: painting
      done:
      - bg57_off
      title: Painting task
      steps:
      - when: robot.docked_station
        do: move_line_3('forward', 8)
        text: When the robot has docked with the Finishing Workstation, carry the workpiece on conveyor belt_b for 8 seconds.
      - when: bg41_on
        do: conveyor_2_run('forward', 13)
        text: When the sensor S1010 reports the workpiece at the holder HD21, transport it on conveyor belt_c for 13 seconds.
      - when: c2_started
        do: release_holder_HD21()
        text: If conveyor belt_c begins to run, release the holder HD21.
      - when: bg21_on
        do: part_verify_painting()
        text: When the sensor S1050 detects the workpiece, check the workpiece for the painting task.
      - when: paint_verified
        do: painting_status_check()
        text: If the workpiece is accepted for processing, verify the state of the painting machine.
      - when: paint_ready
        do: conveyor_2_run('forward', 8)
        text: When the finishing workstation is ready, carry the workpiece on conveyor belt_c for 8 seconds.
      - when: c2_started
        do: release_HD23()
        text: When conveyor belt_c begins to run, lower the holder HD23.
      - when: bg27_on
        do: conveyor_2_run('forward', 2)
        text: When the sensor BG27 detects the workpiece at the outlet of conveyor belt_c, move it on conveyor belt_c for
          2 seconds.
      - when: bg56_on
        do: conveyor_1_run('forward', 13)
        text: When the sensor S1060 reports the workpiece at the infeed of conveyor belt_d, carry it on conveyor belt_d for
          13 seconds.
      - when: bg51_on
        do: fetch_part()
        text: When the sensor S1040 sees the workpiece, load it into the painting machine.
      - when: paint_loaded
        do: drive_painting(color='{{ task.color }}', mode='{{ task.mode }}')
        text: Once the workpiece is loaded, run the painting process with the task's colour and mode as keyword arguments.
      - when: paint_finished
        do: unload_part()
        text: When the painting process is finished, unload the workpiece.
      - when: paint_unloaded
        do: release_H2()
        text: When the workpiece is unloaded, release the holder H2.
      - when: bg57_on
        do: conveyor_1_run('forward', 2)
        text: When the sensor S1020 sees the workpiece at the outlet of conveyor belt_d, move it on conveyor belt_d for 2
          seconds.
  robot:
    name: Robot
    role: responsible for the mobile transport robot that carries workpieces between the stations and to the user, docking
      at a station's exit conveyor belt_a to load and at its entrance conveyor belt_b to unload
    capabilities:
    - load the workpiece from <Storage Station|Testing Workstation|Finishing Workstation> and transport it to <Storage Station|Testing
      Workstation|Finishing Workstation|user>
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
      load_from: belt_a
      unload_to: belt_b
      description: A mobile transport robot that navigates between the stations, the user and its base, and loads or unloads
        one workpiece at a time.
    functions:
    - name: travel_to
      description: This function is used to let the robot navigate to a destination and dock there.
      params:
      - name: destination
        type: string
        enum:
        - Storage Station
        - Testing Workstation
        - Finishing Workstation
        - user
        - base
        description: A station name, 'user' or 'base'.
      examples:
      - travel_to('Testing Workstation')
      - travel_to('user')
      effect:
        type: navigate
        component: robotino
    - name: fetch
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
        function: fetch
        outcome: loaded
      text: Robot confirms that the workpiece is securely loaded.
    - id: load_failed
      trigger:
        kind: outcome
        function: fetch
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
      - fetch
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
      - fetch
      - unload
      on_calls:
      - fetch
      - unload
      until:
      - loaded
      - load_failed
      - unloaded
      - unload_failed
      timeout_s: 60
    expected_reactions:
      navigation_failed: raise_alarm('Robot communication lost')
      load_failed: raise_alarm('Robot could not load the workpiece')
      unload_failed: raise_alarm('Robot could not unload the workpiece')
    sop:
    - name: transport
      done:
      - unloaded
      title: Transport task
      steps:
      - when: request_received
        do: travel_to('{{ data.station }}')
        text: When a request is received from a station, travel to the requesting station.
      - when: docked_empty
        do: fetch()
        text: When the robot has docked with the pick-up station, pick up the workpiece.
      - when: loaded
        do: travel_to('{{ task.destination }}')
        text: When the workpiece is securely loaded, drive to the destination of the task.
      - when: docked_loaded
        do: unload()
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
        - ^S1080 detects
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
