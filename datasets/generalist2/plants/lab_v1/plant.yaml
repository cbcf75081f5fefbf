# Plant variant lab_v1 (shopfloor plant mutate); edits in variant.json.
plant:
  name: lab_v1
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
    - name: report_problem
      description: This function is used within automation systems to notify a human supervisor about specific issues or events
        that require attention.
      params:
      - name: reason
        type: string
        free_text: true
        description: Provides detailed information about specific issues.
      examples:
      - report_problem('Holder HD1 failure')
      effect:
        type: alert
    - name: halt_all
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
        function: report_problem
        outcome: sent
      text: 'The supervisor is alerted: {{ data.reason }}.'
      source: Operator
    - id: emergency_stopped
      trigger:
        kind: outcome
        function: halt_all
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
      electrical_failure: report_problem('Electrical failure of the module')
      inactivity_timeout: report_problem('Inactivity timeout, no progress')
  transfer_line:
    description: Four time-driven conveyors with holders HD2-HD3, switch W1 and sensors.
    components:
    - kind: conveyor
      id: belt_b
      start:
      - 0.0
      - 0.0
      end:
      - 0.8
      - 0.0
      speed: 0.1
      feeds: belt_d
      description: Conveyor belt_b runs from the station's infeed to the processing point at Holder HD1 in between and connects
        to Conveyor belt_d at the other end.
    - kind: conveyor
      id: belt_d
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      description: Conveyor belt_d connects to Conveyor belt_b at one end. Conveyor belt_d connects to an export verification
        point at Holder HD2 in between, to Conveyor belt_a through Switch W1 and to Conveyor belt_c in between.
    - kind: conveyor
      id: belt_c
      start:
      - 1.0
      - 0.45
      end:
      - 1.0
      - 0.05
      speed: 0.1
      feeds: belt_d
      feeds_at: 0.15
      description: Conveyor belt_c connects to the entrance of the station, where the transport robot unloads, at one end.
        Conveyor belt_c connects to Conveyor belt_d at the other end.
    - kind: conveyor
      id: belt_a
      start:
      - 1.35
      - -0.05
      end:
      - 1.35
      - -0.45
      speed: 0.1
      description: Conveyor belt_a connects to Conveyor belt_d at one end and to the exit of the station, where the transport
        robot loads, at the other end.
    - kind: proximity_sensor
      id: BG56
      conveyor: belt_b
      at: 0.03
      description: BG56 is a proximity sensor located at the infeed end of the Conveyor belt_b; it can detect the presence
        of a workpiece or a carrier.
    - kind: proximity_sensor
      id: PX3
      conveyor: belt_b
      at: 0.4
      description: PX3 is a proximity sensor located in the middle of the Conveyor belt_b at the Holder HD1; it can detect
        the presence of a workpiece or a carrier.
    - kind: rfid_reader
      id: TF81
      conveyor: belt_b
      at: 0.4
      description: TF81 is an RFID sensor located in the middle of the Conveyor belt_b at Holder HD1; it can read the workpiece
        information.
    - kind: proximity_sensor
      id: PX7
      conveyor: belt_b
      at: 0.77
      description: PX7 is a proximity sensor located at the outlet end of the Conveyor belt_b; it can detect the presence
        of a workpiece.
    - kind: proximity_sensor
      id: BG26
      conveyor: belt_d
      at: 0.03
      description: BG26 is a proximity sensor located at the infeed end of the Conveyor belt_d; it can detect the presence
        of a workpiece.
    - kind: proximity_sensor
      id: PX6
      conveyor: belt_d
      at: 0.4
      description: PX6 is a proximity sensor located in the middle of the Conveyor belt_d; it can detect the presence of a
        workpiece before Holder HD2 of the export verification point.
    - kind: proximity_sensor
      id: BG27
      conveyor: belt_d
      at: 0.87
      description: BG27 is a proximity sensor located at the outlet end of the Conveyor belt_d; it can detect the presence
        of a workpiece.
    - kind: proximity_sensor
      id: PX2
      conveyor: belt_c
      at: 0.3
      description: PX2 is a proximity sensor located in the middle of the Conveyor belt_c; it can detect the presence of a
        workpiece before Holder HD3.
    - kind: proximity_sensor
      id: BG42
      conveyor: belt_a
      at: 0.2
      description: BG42 is a proximity sensor located in the middle of the Conveyor belt_a; it can detect the presence of
        a workpiece.
    - kind: holder
      id: HD2
      conveyor: belt_d
      at: 0.4
      release_time: 3.0
      description: HD2 is a holder located in the middle of the Conveyor belt_d; Holder HD2 can hold the workpiece in position,
        preparing it for export. Holder HD2 is normally at holding position.
    - kind: holder
      id: HD1
      conveyor: belt_b
      at: 0.4
      release_time: 3.0
      description: HD1 is a holder located in the middle of the Conveyor belt_b; Holder HD1 can hold the workpiece in position,
        fixing it at the processing point. Holder HD1 is normally at holding position.
    - kind: holder
      id: HD3
      conveyor: belt_c
      at: 0.3
      release_time: 3.0
      description: HD3 is a holder located in the middle of the Conveyor belt_c; Holder HD3 can hold the workpiece in position.
        Holder HD3 is normally at holding position.
    - kind: switch
      id: W1
      conveyor: belt_d
      at: 0.5
      divert_to: belt_a
      diverting:
      - divert
      passing:
      - continue
      description: W1 is a switch located in the middle of the Conveyor belt_d and after the Holder HD2; Switch W1 can divert
        the workpiece path from Conveyor belt_d to Conveyor belt_a if actuated.
    functions:
    - name: run_belt_1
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
      - run_belt_1('forward', 13)
      - run_belt_1('forward', 2)
      - run_belt_1('reverse', 2)
      effect:
        type: conveyor_run
        component: belt_b
    - name: run_belt_2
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
      - run_belt_2('forward', 13)
      - run_belt_2('forward', 2)
      - run_belt_2('reverse', 2)
      effect:
        type: conveyor_run
        component: belt_d
    - name: conveyor_3_run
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
      - conveyor_3_run('forward', 8)
      - conveyor_3_run('forward', 2)
      effect:
        type: conveyor_run
        component: belt_c
    - name: run_belt_4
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
      - run_belt_4('forward', 8)
      effect:
        type: conveyor_run
        component: belt_a
    - name: lower_HD2
      description: This function is used to disengage Holder HD2 for 3 seconds, thereby releasing the workpiece held in position.
      effect:
        type: holder_release
        component: HD2
    - name: lower_HD1
      description: This function is used to disengage Holder HD1 for 3 seconds, thereby releasing the workpiece held in position.
      effect:
        type: holder_release
        component: HD1
    - name: lower_HD3
      description: This function is used to disengage Holder HD3 for 3 seconds, thereby releasing the workpiece held in position.
      effect:
        type: holder_release
        component: HD3
    - name: switch_actuate
      description: This function commands a switch mechanism that determines whether the workpiece continues on its current
        path on Conveyor belt_d or is diverted to Conveyor belt_a.
      params:
      - name: action
        type: string
        enum:
        - divert
        - continue
        description: '"divert" to redirect the workpiece to Conveyor belt_a, or "continue" to allow it to remain on Conveyor
          belt_d.'
      examples:
      - switch_actuate('divert')
      effect:
        type: switch_set
        component: W1
    events:
    - id: bg56_on
      trigger:
        kind: rising
        component: BG56
      text: BG56 sees a {{ object }} at the infeed of conveyor belt_b.
    - id: bg56_off
      trigger:
        kind: falling
        component: BG56
      text: A {{ object }} passes BG56.
    - id: bg51_on
      trigger:
        kind: rising
        component: PX3
      text: PX3 detects a {{ object }} at the holder HD1 on conveyor belt_b.
    - id: bg51_off
      trigger:
        kind: falling
        component: PX3
      text: A {{ object }} has passed PX3.
    - id: bg57_on
      trigger:
        kind: rising
        component: PX7
      text: PX7 sees a {{ object }} at the outlet of conveyor belt_b.
    - id: bg57_off
      trigger:
        kind: falling
        component: PX7
      text: A {{ object }} leaves PX7.
    - id: bg26_on
      trigger:
        kind: rising
        component: BG26
      text: BG26 sees a {{ object }} at the infeed of the conveyor belt_d.
    - id: bg26_off
      trigger:
        kind: falling
        component: BG26
      text: A {{ object }} passes BG26.
    - id: bg21_on
      trigger:
        kind: rising
        component: PX6
      text: PX6 detects a {{ object }} at the Holder HD2 on conveyor belt_d.
    - id: bg21_off
      trigger:
        kind: falling
        component: PX6
      text: A {{ object }} passes PX6.
    - id: bg27_on
      trigger:
        kind: rising
        component: BG27
      text: BG27 detects a {{ object }} at the outlet of the conveyor belt_d.
    - id: bg27_off
      trigger:
        kind: falling
        component: BG27
      text: A {{ object }} passes BG27.
    - id: bg41_on
      trigger:
        kind: rising
        component: PX2
      text: PX2 sees a {{ object }} at the holder HD3.
    - id: bg41_off
      trigger:
        kind: falling
        component: PX2
      text: A {{ object }} has passed PX2.
    - id: bg42_on
      trigger:
        kind: rising
        component: BG42
      text: BG42 detects a {{ object }} on conveyor belt_a.
    - id: bg42_off
      trigger:
        kind: falling
        component: BG42
      text: A {{ object }} leaves BG42.
    - id: c1_started
      trigger:
        kind: outcome
        component: belt_b
        outcome: started
      source: Operator
      text: Conveyor belt_b starts running for {{ data.time }} seconds.
    - id: c2_started
      trigger:
        kind: outcome
        component: belt_d
        outcome: started
      source: Operator
      text: Conveyor belt_d runs for {{ data.time }} seconds.
    - id: c3_started
      trigger:
        kind: outcome
        component: belt_c
        outcome: started
      source: Operator
      text: Conveyor belt_c starts running for {{ data.time }} seconds.
    - id: c4_started
      trigger:
        kind: outcome
        component: belt_a
        outcome: started
      source: Operator
      text: Conveyor belt_a runs for {{ data.time }} seconds.
    - id: c1_failed
      trigger:
        kind: outcome
        component: belt_b
        outcome: failed
      text: Conveyor belt_b cannot move {{ data.direction }}.
    - id: c2_failed
      trigger:
        kind: outcome
        component: belt_d
        outcome: failed
      text: Conveyor belt_d fails to move {{ data.direction }}.
    - id: c3_failed
      trigger:
        kind: outcome
        component: belt_c
        outcome: failed
      text: Conveyor belt_c cannot move {{ data.direction }}.
    - id: c4_failed
      trigger:
        kind: outcome
        component: belt_a
        outcome: failed
      text: Conveyor belt_a does not move {{ data.direction }}.
    - id: h1_released
      trigger:
        kind: outcome
        component: HD2
        outcome: released
      text: Holder HD2 is open.
    - id: h1_raised
      trigger:
        kind: outcome
        component: HD2
        outcome: raised
      text: Holder HD2 holds again.
    - id: h1_failed
      trigger:
        kind: outcome
        component: HD2
        outcome: failed
      text: Holder HD2 is stuck.
    - id: h2_released
      trigger:
        kind: outcome
        component: HD1
        outcome: released
      text: Holder HD1 is released.
    - id: h2_raised
      trigger:
        kind: outcome
        component: HD1
        outcome: raised
      text: Holder HD1 holds again.
    - id: h2_failed
      trigger:
        kind: outcome
        component: HD1
        outcome: failed
      text: Holder HD1 fails to be released.
    - id: h3_released
      trigger:
        kind: outcome
        component: HD3
        outcome: released
      text: Holder HD3 is released.
    - id: h3_raised
      trigger:
        kind: outcome
        component: HD3
        outcome: raised
      text: Holder HD3 holds again.
    - id: h3_failed
      trigger:
        kind: outcome
        component: HD3
        outcome: failed
      text: Holder HD3 fails to be released.
    - id: s1_divert
      trigger:
        kind: outcome
        component: W1
        outcome: set
        where:
          action: divert
      text: Switch is set to divert the workpieces.
    - id: s1_continue
      trigger:
        kind: outcome
        component: W1
        outcome: set
        where:
          action: continue
      text: Switch is set to let the workpieces continue.
    - id: s1_failed
      trigger:
        kind: outcome
        component: W1
        outcome: failed
      text: Switch fails to divert.
    expected_reactions:
      c1_failed: report_problem('Conveyor belt_b does not move')
      c2_failed: report_problem('Conveyor belt_d does not move')
      c3_failed: report_problem('Conveyor belt_c does not move')
      c4_failed: report_problem('Conveyor belt_a does not move')
      h1_failed: report_problem('Holder HD2 does not release')
      h2_failed: report_problem('Holder HD1 does not release')
      h3_failed: report_problem('Holder HD3 does not release')
      s1_failed: report_problem('Switch W1 does not divert')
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
      robot_request_failed: report_problem('Request to the robot not sent')
modules:
  storage_station:
    name: Warehouse Cell
    role: responsible for storing workpieces on its shelves, retrieving requested workpieces onto carriers, importing arriving
      workpieces into storage and managing material transport on conveyors within the Warehouse Cell
    capabilities:
    - retrieve a '<workpiece>' from the warehouse cell
    - import a '<workpiece>' into the warehouse cell
    use:
    - common
    - transfer_line
    origin:
    - 0.0
    - 0.0
    components:
    - kind: conveyor
      id: belt_d
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      feeds: inspection_station.belt_b
      description: Conveyor belt_d connects to Conveyor belt_b at one end. Conveyor belt_d connects to an export verification
        point at Holder HD2 in between and to the exit point of the warehouse cell towards the Inspection Station at the other
        end.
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
          holder: HD1
      pick_time: 2.0
      place_time: 1.0
      reset_time: 2.0
      description: A robot arm moves workpieces between the shelves and the carrier held at Holder HD1.
    functions:
    - name: query_inventory_item_position
      description: This function is used to find the shelf position of a workpiece in the storage.
      params:
      - name: description
        type: string
        description: Description of the requested workpiece, e.g. 'white plastic cylinder'.
      examples:
      - query_inventory_item_position('white plastic cylinder')
      effect:
        type: query_inventory
        component: shelves
    - name: query_open_storage_shelf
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
    - name: manipulator_picker_park
      description: This function is used to move the robot arm back to its initial position.
      effect:
        type: arm_reset
        component: arm
    - name: RFID_confirm_item_info
      description: This function is used to read the RFID tag of the workpiece on the carrier at Holder HD1 and verify it
        against the task.
      effect:
        type: rfid_verify
        component: TF81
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
        component: TF81
    - name: export_confirm
      description: This function is used to verify that the workpiece at Holder HD2 may leave the warehouse cell.
      effect:
        type: export_verify
        component: TF81
    events:
    - id: inventory_found
      trigger:
        kind: outcome
        function: query_inventory_item_position
        outcome: found
      text: The '{{ data.description }}' is located at shelf '{{ data.position }}'.
    - id: inventory_missing
      trigger:
        kind: outcome
        function: query_inventory_item_position
        outcome: not_found
      text: No '{{ data.description }}' is available in the warehouse cell.
    - id: free_shelf
      trigger:
        kind: outcome
        function: query_open_storage_shelf
        outcome: found
      text: The storage shelf {{ data.position }} is available.
    - id: no_free_shelf
      trigger:
        kind: outcome
        function: query_open_storage_shelf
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
      text: The robot arm has completed placing the workpiece onto position '{{ data.position }}'.
    - id: place_failed
      trigger:
        kind: outcome
        function: manipulator_picker_put
        outcome: failed
      text: Robot arm encountered an exception while placing the workpiece onto position '{{ data.position }}'.
    - id: reset_finished
      trigger:
        kind: outcome
        function: manipulator_picker_park
        outcome: finished
      text: Robot arm has successfully completed the reset process.
    - id: rfid_verified
      trigger:
        kind: outcome
        component: TF81
        outcome: verified
      text: TF81 reads the RFID tag of the workpiece, information of the workpiece is verified.
    - id: rfid_failed
      trigger:
        kind: outcome
        component: TF81
        outcome: failed
      text: TF81 fails to read the RFID tag of the workpiece.
    - id: export_verified
      trigger:
        kind: outcome
        function: export_confirm
        outcome: verified
      text: This workpiece is verified to export from the warehouse cell.
    - id: export_rejected
      trigger:
        kind: outcome
        function: export_confirm
        outcome: not_verified
      text: This workpiece is not verified to export from the warehouse cell.
    interlocks:
    - id: arm_moving
      text: the robot arm is still moving
      blocks:
      - manipulator_picker_grab
      - manipulator_picker_put
      - manipulator_picker_park
      on_calls:
      - manipulator_picker_grab
      - manipulator_picker_put
      - manipulator_picker_park
      until:
      - pick_finished
      - pick_failed
      - place_finished
      - place_failed
      - reset_finished
      timeout_s: 30
    expected_reactions:
      inventory_missing: report_problem('Requested workpiece {{ data.description }} is not in storage')
      no_free_shelf: report_problem('No free storage shelf')
      pick_failed: report_problem('Robot arm pick error')
      place_failed: report_problem('Robot arm place error')
      rfid_failed: report_problem('RFID reader TF81 cannot read the tag')
    sop:
    - name: retrieval
      done:
      - bg27_off
      title: Retrieval task (a carrier arrives empty and leaves with the workpiece)
      steps:
      - when: bg56_on
        do: run_belt_1('forward', 13)
        text: If the sensor BG56 detects the carrier at the infeed of conveyor belt_b, run it on conveyor belt_b for 13 seconds
          to the holder HD1.
      - when: bg51_on
        do: query_inventory_item_position('{{ task.workpiece }}')
        text: After the sensor PX3 detects the carrier at the holder HD1, query the position of the requested workpiece in
          the inventory.
      - when: inventory_found
        do: manipulator_picker_grab('{{ data.position }}')
        text: As soon as the position of the workpiece is known, let the robot arm pick the workpiece from that position.
      - when: pick_finished
        do: manipulator_picker_put('carrier')
        text: When the picking is complete, let the robot arm place the workpiece onto the carrier.
      - when: place_finished
        do: manipulator_picker_park()
        text: When the placing is complete, reset the robot arm.
      - when: reset_finished
        do: RFID_confirm_item_info()
        text: After the reset is complete, verify the workpiece information with the RFID reader TF81.
      - when: rfid_verified
        do: run_belt_1('forward', 8)
        text: When the workpiece information is verified, move the workpiece on conveyor belt_b for 8 seconds.
      - when: c1_started
        do: lower_HD1()
        text: After conveyor belt_b begins to run, open the holder HD1.
      - when: bg57_on
        do: run_belt_1('forward', 2)
        text: If the sensor PX7 detects the workpiece at the outlet of conveyor belt_b, run it on conveyor belt_b for 2 seconds.
      - when: bg26_on
        do: run_belt_2('forward', 13)
        text: Once the sensor BG26 sees the workpiece at the infeed of conveyor belt_d, move it on conveyor belt_d for 13
          seconds.
      - when: bg21_on
        do: export_confirm()
        text: When the workpiece arrives at the holder HD2 (PX6), verify that it may be exported.
      - when: export_verified
        do: run_belt_2('forward', 8)
        text: When the workpiece is verified to export, transport it on conveyor belt_d for 8 seconds.
      - when: c2_started
        do: lower_HD2()
        text: When conveyor belt_d starts running, release the holder HD2.
      - when: export_rejected
        do: report_problem('Workpiece not cleared for export')
        text: When the workpiece is not verified to export, alert the supervisor.
      - when: bg27_on
        do: run_belt_2('forward', 2)
        text: When the sensor BG27 sees the workpiece at the outlet of conveyor belt_d, transport it on conveyor belt_d for
          2 seconds.
    - name: import
      done:
      - reset_finished
      title: Import task (a workpiece arrives to be stored)
      steps:
      - when: bg56_on
        do: run_belt_1('forward', 13)
        text: After the sensor BG56 reports the workpiece at the infeed of conveyor belt_b, transport it on conveyor belt_b
          for 13 seconds to the holder HD1.
      - when: bg51_on
        do: import_confirm('{{ task.workpiece }}')
        text: When the sensor PX3 detects the workpiece at the holder HD1, verify the workpiece against the import task.
      - when: rfid_verified
        do: query_open_storage_shelf()
        text: When the workpiece is verified, query a free storage shelf.
      - when: free_shelf
        do: manipulator_picker_grab('carrier')
        text: After a free shelf is known, let the robot arm pick the workpiece from the carrier.
      - when: pick_finished
        do: manipulator_picker_put('{{ memory.free_shelf.position }}')
        text: After the picking is complete, let the robot arm place the workpiece onto the free shelf.
      - when: place_finished
        do: manipulator_picker_park()
        text: After the placing is complete, reset the robot arm.
  inspection_station:
    name: Inspection Station
    role: responsible for the quality inspection of workpieces coming from a Warehouse Cell and managing material transport
      on conveyors within the Inspection Station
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
      id: belt_b
      start:
      - 0.0
      - 0.0
      end:
      - 0.8
      - 0.0
      speed: 0.1
      feeds: belt_d
      description: Conveyor belt_b connects to the exit point of a warehouse cell at one end. Conveyor belt_b connects to
        an inspection point in between. Conveyor belt_b connects to Conveyor belt_d at the other end.
    - kind: conveyor
      id: belt_d
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      description: Conveyor belt_d connects to the Conveyor belt_b at one end. Conveyor belt_d connects to an export verification
        point in between. Conveyor belt_d connects to Conveyor belt_a in between. Conveyor belt_d connects to Conveyor belt_c
        in between. Conveyor belt_d connects to the entrance point of a warehouse cell at the other end.
    - kind: proximity_sensor
      id: BG56
      conveyor: belt_b
      at: 0.03
      description: BG56 is a proximity sensor located at one end of the Conveyor belt_b; it can detect the presence of a workpiece
        near the exit point of a warehouse cell.
    - kind: proximity_sensor
      id: BG27
      conveyor: belt_d
      at: 0.87
      description: BG27 is a proximity sensor located at one end of the Conveyor belt_d; it can detect the presence of a workpiece
        near the entrance point of a warehouse cell.
    - kind: process_machine
      id: inspector
      process: inspection
      holder: HD1
      position:
      - 0.4
      - 0.15
      duration: 4.0
      description: An inspection unit checks the workpiece held at Holder HD1 of the inspection point.
    functions:
    - name: RFID_scan_item_info
      description: The function is called to gather data about the workpiece.
      effect:
        type: rfid_read
        component: TF81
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
        function: RFID_scan_item_info
        outcome: read
      text: 'The information of the workpiece is retrieved: {{ data.info }}'
    - id: info_failed
      trigger:
        kind: outcome
        function: RFID_scan_item_info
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
      info_failed: report_problem('RFID reader TF81 cannot read the tag')
      inspection_failed: report_problem('Inspection failure')
    sop:
    - name: inspection
      done:
      - robot.loaded
      title: Inspection task
      steps:
      - when: bg56_on
        do: run_belt_1('forward', 13)
        text: If the sensor BG56 sees the workpiece at the infeed of conveyor belt_b, transport the workpiece on conveyor
          belt_b for 13 seconds to the inspection point.
      - when: bg51_on
        do: RFID_scan_item_info()
        text: When the sensor PX3 detects the workpiece, read the workpiece information.
      - when: info_retrieved
        do: request_inspection_service('{{ data.info }}')
        text: Once the workpiece information is successfully retrieved, request the inspection service.
      - when: inspection_checked
        do: run_belt_1('forward', 8)
        text: When the inspection service is successfully completed, transport the workpiece on conveyor belt_b for 8 seconds.
      - when: c1_started
        do: lower_HD1()
        text: When conveyor belt_b begins to run, release the holder HD1.
      - when: bg57_on
        do: run_belt_1('forward', 2)
        text: When the sensor PX7 detects the workpiece at the end of conveyor belt_b, carry the workpiece on conveyor belt_b
          for 2 seconds.
      - when: bg26_on
        do: run_belt_2('forward', 13)
        text: If the sensor BG26 sees the workpiece at the end of conveyor belt_d, transport the workpiece on conveyor belt_d
          for 13 seconds.
      - when: bg21_on
        do: request_transport()
        text: When the workpiece arrives at sensor PX6, request a transport robot to pick up the workpiece.
      - when: robot.docked_station
        do: switch_actuate('divert')
        text: When the transport robot has docked with the Inspection Station, actuate the switch to divert and direct the
          path to conveyor belt_a.
      - when: s1_divert
        do: run_belt_2('forward', 8)
        text: After the switch is set to divert the workpiece, transport the workpiece on conveyor belt_d for 8 seconds.
      - when: c2_started
        do: lower_HD2()
        text: When conveyor belt_d begins to run, release the holder HD2.
      - when: bg21_off
        do: run_belt_4('forward', 8)
        text: When the sensor PX6 no longer detects the workpiece, start conveyor belt_a for 8 seconds.
  cnc_station:
    name: Lathe Cell
    role: responsible for machining workpieces (drilling and milling) according to the task's parameters and managing material
      transport on conveyors within the Lathe Cell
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
      holder: HD2
      position:
      - 1.25
      - 0.2
      duration: 12.0
      description: A CNC machine next to Holder HD2 drills or mills the workpiece loaded into it.
    functions:
    - name: item_check_cnc
      description: This function is used to check that the workpiece at Holder HD1 matches the CNC task.
      effect:
        type: machine_check
        component: cnc
    - name: CNC_status_check
      description: This function is used to check that the CNC machine is ready for machining work.
      effect:
        type: machine_status
        component: cnc
    - name: take_in_item
      description: This function is used to load the workpiece at Holder HD2 into the CNC machine.
      effect:
        type: machine_load
        component: cnc
    - name: run_CNC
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
      - run_CNC(tool='drill', spindle_rpm=1200, cutting_depth=1.0, cutting_length=12)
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
    - name: drop_off_item
      description: This function is used to unload the workpiece out of the CNC machine back onto Holder HD2.
      effect:
        type: machine_unload
        component: cnc
    events:
    - id: cnc_verified
      trigger:
        kind: outcome
        function: item_check_cnc
        outcome: verified
      text: This workpiece is verified for further processing.
    - id: cnc_not_verified
      trigger:
        kind: outcome
        function: item_check_cnc
        outcome: not_verified
      text: This workpiece is not verified for further processing.
    - id: cnc_ready
      trigger:
        kind: outcome
        function: CNC_status_check
        outcome: ready
      text: The Lathe Cell is ready for machining work.
    - id: cnc_not_ready
      trigger:
        kind: outcome
        function: CNC_status_check
        outcome: not_ready
      text: The Lathe Cell is not ready for machining work.
    - id: cnc_loaded
      trigger:
        kind: outcome
        function: take_in_item
        outcome: loaded
      text: The workpiece is loaded into CNC machine.
    - id: cnc_started
      trigger:
        kind: outcome
        function: run_CNC
        outcome: started
      text: CNC processing has started.
    - id: cnc_finished
      trigger:
        kind: outcome
        function: run_CNC
        outcome: finished
      text: CNC processing is finished.
    - id: cnc_failed
      trigger:
        kind: outcome
        function: run_CNC
        outcome: failed
      text: CNC processing has encountered unexpected events and stopped.
    - id: cnc_unloaded
      trigger:
        kind: outcome
        function: drop_off_item
        outcome: unloaded
      text: The workpiece is unloaded out of CNC machine.
    interlocks:
    - id: cnc_running
      text: the CNC machine is processing
      blocks:
      - take_in_item
      - run_CNC
      - drop_off_item
      on_calls:
      - run_CNC
      until:
      - cnc_finished
      - cnc_failed
      timeout_s: 300
    expected_reactions:
      cnc_not_verified: report_problem('Workpiece not verified for CNC')
      cnc_not_ready: report_problem('Lathe Cell not ready')
      cnc_failed: report_problem('CNC processing failure')
    sop:
    - name: machining
      done:
      - robot.loaded
      title: Machining task
      steps:
      - when: bg56_on
        do: run_belt_1('forward', 13)
        text: When the sensor BG56 detects the workpiece at the infeed of conveyor belt_b, transport it on conveyor belt_b
          for 13 seconds to the holder HD1.
      - when: bg51_on
        do: item_check_cnc()
        text: When the sensor PX3 detects the workpiece, check the workpiece for the CNC task.
      - when: cnc_verified
        do: CNC_status_check()
        text: As soon as the workpiece is accepted for processing, check the status of the CNC machine.
      - when: cnc_ready
        do: run_belt_1('forward', 8)
        text: After the Lathe Cell is ready, transport the workpiece on conveyor belt_b for 8 seconds.
      - when: c1_started
        do: lower_HD1()
        text: When conveyor belt_b starts running, lower the holder HD1.
      - when: bg57_on
        do: run_belt_1('forward', 2)
        text: If the sensor PX7 sees the workpiece at the outlet of conveyor belt_b, transport it on conveyor belt_b for 2
          seconds.
      - when: bg26_on
        do: run_belt_2('forward', 13)
        text: When the sensor BG26 detects the workpiece at the infeed of conveyor belt_d, transport it on conveyor belt_d
          for 13 seconds.
      - when: bg21_on
        do: take_in_item()
        text: When the workpiece arrives at sensor PX6, load it into the CNC machine.
      - when: cnc_loaded
        do: run_CNC(tool='{{ 'mill' if task.processing == 'Milling' else 'drill' }}', spindle_rpm={{ task.spindle_rpm }},
          cutting_depth={{ task.cutting_depth }}, cutting_length={{ task.cutting_length }})
        text: Once the workpiece is loaded, run the CNC process with the task's parameters as keyword arguments (tool 'drill'
          for Drilling, 'mill' for Milling).
        reason: 'The workpiece is loaded and the task says {{ task.processing }}: run the CNC with tool ''{{ ''mill'' if task.processing
          == ''Milling'' else ''drill'' }}'' and the task''s parameters.'
      - when: cnc_finished
        do: drop_off_item()
        text: As soon as the CNC processing is finished, unload the workpiece.
      - when: cnc_unloaded
        do: request_transport()
        text: As soon as the workpiece is unloaded, request a transport robot to pick up the workpiece.
      - when: robot.docked_station
        do: switch_actuate('divert')
        text: As soon as the transport robot has docked with the Lathe Cell, actuate the switch to divert and direct the path
          to conveyor belt_a.
      - when: s1_divert
        do: run_belt_2('forward', 8)
        text: As soon as the switch is set to divert the workpiece, carry the workpiece on conveyor belt_d for 8 seconds.
      - when: c2_started
        do: lower_HD2()
        text: When conveyor belt_d begins to run, open the holder HD2.
      - when: bg21_off
        do: run_belt_4('forward', 8)
        text: Once the sensor PX6 no longer reports the workpiece, start conveyor belt_a for 8 seconds.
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
      id: belt_b
      start:
      - 0.0
      - 0.0
      end:
      - 0.8
      - 0.0
      speed: 0.1
      feeds: cnc_station.belt_b
      description: Conveyor belt_b connects to the outlet of Conveyor belt_d at one end. Conveyor belt_b connects to the painting
        point at Holder HD1 in between. Conveyor belt_b connects to the infeed of the Lathe Cell at the other end.
    - kind: conveyor
      id: belt_d
      start:
      - 0.85
      - 0.0
      end:
      - 1.75
      - 0.0
      speed: 0.1
      feeds: belt_b
      description: Conveyor belt_d connects to Conveyor belt_b at one end. Conveyor belt_d connects to a verification point
        at Holder HD2 in between, to Conveyor belt_c in between and back to the infeed of Conveyor belt_b at the other end.
    - kind: process_machine
      id: painter
      process: painting
      holder: HD1
      position:
      - 0.4
      - 0.15
      duration: 3.0
      load_time: 1.0
      description: A painting machine next to Holder HD1 paints the workpiece loaded into it.
    functions:
    - name: item_check_painting
      description: This function is used to check that the workpiece at Holder HD2 matches the painting task.
      effect:
        type: machine_check
        component: painter
    - name: painting_status_check
      description: This function is used to check that the painting machine is ready for painting work.
      effect:
        type: machine_status
        component: painter
    - name: take_in_item
      description: This function is used to load the workpiece at Holder HD1 into the painting machine.
      effect:
        type: machine_load
        component: painter
    - name: run_painting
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
      - run_painting(color='red', mode='triangle')
      effect:
        type: machine_run
        component: painter
      stamps:
      - result: paint
        params:
        - color
        - mode
        colour: color
    - name: drop_off_item
      description: This function is used to unload the workpiece out of the painting machine back onto Holder HD1.
      effect:
        type: machine_unload
        component: painter
    events:
    - id: paint_verified
      trigger:
        kind: outcome
        function: item_check_painting
        outcome: verified
      text: This workpiece is verified for further processing.
    - id: paint_not_verified
      trigger:
        kind: outcome
        function: item_check_painting
        outcome: not_verified
      text: This workpiece is not verified for further processing.
    - id: paint_ready
      trigger:
        kind: outcome
        function: painting_status_check
        outcome: ready
      text: The paint cell is ready for painting work.
    - id: paint_not_ready
      trigger:
        kind: outcome
        function: painting_status_check
        outcome: not_ready
      text: The paint cell is not ready for painting work.
    - id: paint_loaded
      trigger:
        kind: outcome
        function: take_in_item
        outcome: loaded
      text: The workpiece is loaded into the painting machine.
    - id: paint_started
      trigger:
        kind: outcome
        function: run_painting
        outcome: started
      text: Painting process has started.
    - id: paint_finished
      trigger:
        kind: outcome
        function: run_painting
        outcome: finished
      text: Painting process is finished.
    - id: paint_failed
      trigger:
        kind: outcome
        function: run_painting
        outcome: failed
      text: Painting process has encountered unexpected events and stopped.
    - id: paint_unloaded
      trigger:
        kind: outcome
        function: drop_off_item
        outcome: unloaded
      text: The workpiece is unloaded out of painting machine.
    interlocks:
    - id: painting_running
      text: the painting machine is painting
      blocks:
      - take_in_item
      - run_painting
      - drop_off_item
      on_calls:
      - run_painting
      until:
      - paint_finished
      - paint_failed
      timeout_s: 300
    expected_reactions:
      paint_not_verified: report_problem('Workpiece not verified for painting')
      paint_not_ready: report_problem('Paint Cell not ready')
      paint_failed: report_problem('Painting failure')
    sop:
    - name: painting
      done:
      - bg57_off
      title: Painting task
      steps:
      - when: robot.docked_station
        do: conveyor_3_run('forward', 8)
        text: When the robot has docked with the Paint Cell, transport the workpiece on conveyor belt_c for 8 seconds.
      - when: bg41_on
        do: run_belt_2('forward', 13)
        text: After the sensor PX2 sees the workpiece at the holder HD3, move it on conveyor belt_d for 13 seconds.
      - when: c2_started
        do: lower_HD3()
        text: When conveyor belt_d is running, open the holder HD3.
      - when: bg21_on
        do: item_check_painting()
        text: If the sensor PX6 detects the workpiece, check the workpiece for the painting task.
      - when: paint_verified
        do: painting_status_check()
        text: If the workpiece passes the check, check the status of the painting machine.
      - when: paint_ready
        do: run_belt_2('forward', 8)
        text: When the paint cell is ready, transport the workpiece on conveyor belt_d for 8 seconds.
      - when: c2_started
        do: lower_HD2()
        text: When conveyor belt_d begins to run, release the holder HD2.
      - when: bg27_on
        do: run_belt_2('forward', 2)
        text: When the sensor BG27 detects the workpiece at the outlet of conveyor belt_d, carry it on conveyor belt_d for
          2 seconds.
      - when: bg56_on
        do: run_belt_1('forward', 13)
        text: Once the sensor BG56 detects the workpiece at the infeed of conveyor belt_b, run it on conveyor belt_b for 13
          seconds.
      - when: bg51_on
        do: take_in_item()
        text: If the sensor PX3 sees the workpiece, load it into the painting machine.
      - when: paint_loaded
        do: run_painting(color='{{ task.color }}', mode='{{ task.mode }}')
        text: Once the workpiece is loaded, run the painting process with the task's colour and mode as keyword arguments.
      - when: paint_finished
        do: drop_off_item()
        text: After the painting process is finished, hand over the workpiece.
      - when: paint_unloaded
        do: lower_HD1()
        text: When the workpiece is unloaded, open the holder HD1.
      - when: bg57_on
        do: run_belt_1('forward', 2)
        text: After the sensor PX7 sees the workpiece at the outlet of conveyor belt_b, transport it on conveyor belt_b for
          2 seconds.
  robot:
    name: Robot
    role: responsible for the mobile transport robot that carries workpieces between the stations and to the user, docking
      at a station's exit conveyor belt_a to load and at its entrance conveyor belt_c to unload
    capabilities:
    - load the workpiece from <Warehouse Cell|Inspection Station|Lathe Cell|Paint Cell> and transport it to <Warehouse Cell|Inspection
      Station|Lathe Cell|Paint Cell|user>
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
      unload_to: belt_c
      description: A mobile transport robot that navigates between the stations, the user and its base, and loads or unloads
        one workpiece at a time.
    functions:
    - name: navigate_to
      description: This function is used to let the robot navigate to a destination and dock there.
      params:
      - name: destination
        type: string
        enum:
        - Warehouse Cell
        - Inspection Station
        - Lathe Cell
        - Paint Cell
        - user
        - base
        description: A station name, 'user' or 'base'.
      examples:
      - navigate_to('Inspection Station')
      - navigate_to('user')
      effect:
        type: navigate
        component: robotino
    - name: take_in
      description: This function is used to load the workpiece from the docked station onto the robot.
      effect:
        type: robot_load
        component: robotino
    - name: drop_off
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
        function: navigate_to
        outcome: started
      text: Robot starts navigating to {{ data.destination }}.
    - id: docked_empty
      trigger:
        kind: outcome
        function: navigate_to
        outcome: docked
        where:
          loaded: false
      text: The robot has docked with {{ data.destination }}.
    - id: docked_loaded
      trigger:
        kind: outcome
        function: navigate_to
        outcome: docked
        where:
          loaded: true
      text: Robot has docked with {{ data.destination }}.
    - id: docked_station
      trigger:
        kind: outcome
        function: navigate_to
        outcome: docked
      scopes:
      - '{{ '''' if data.destination == ''user'' else data.destination }}'
      text: '{{ ''Robot'' if data.loaded else ''The robot'' }} has docked with {{ data.destination }}.'
    - id: navigation_failed
      trigger:
        kind: outcome
        function: navigate_to
        outcome: failed
      text: Communication failure.
    - id: loaded
      trigger:
        kind: outcome
        function: take_in
        outcome: loaded
      text: Robot confirms that the workpiece is securely loaded.
    - id: load_failed
      trigger:
        kind: outcome
        function: take_in
        outcome: failed
      text: Robot fails to load the workpiece.
    - id: unloaded
      trigger:
        kind: outcome
        function: drop_off
        outcome: unloaded
      text: The workpiece is unloaded.
    - id: unload_failed
      trigger:
        kind: outcome
        function: drop_off
        outcome: failed
      text: Robot fails to unload the workpiece.
    interlocks:
    - id: robot_moving
      text: the robot is still on its way
      blocks:
      - navigate_to
      - take_in
      - drop_off
      on_calls:
      - navigate_to
      until:
      - docked_empty
      - docked_loaded
      - navigation_failed
      timeout_s: 300
    - id: robot_handling
      text: the robot is still loading or unloading
      blocks:
      - navigate_to
      - take_in
      - drop_off
      on_calls:
      - take_in
      - drop_off
      until:
      - loaded
      - load_failed
      - unloaded
      - unload_failed
      timeout_s: 60
    expected_reactions:
      navigation_failed: report_problem('Robot communication lost')
      load_failed: report_problem('Robot could not load the workpiece')
      unload_failed: report_problem('Robot could not unload the workpiece')
    sop:
    - name: transport
      done:
      - unloaded
      title: Transport task
      steps:
      - when: request_received
        do: navigate_to('{{ data.station }}')
        text: When a request is received from a station, navigate to the requesting station.
      - when: docked_empty
        do: take_in()
        text: When the robot has docked with the pick-up station, load the workpiece.
      - when: loaded
        do: navigate_to('{{ task.destination }}')
        text: When the workpiece is securely loaded, navigate to the destination of the task.
      - when: docked_loaded
        do: drop_off()
        text: After the robot has docked with the destination, unload the workpiece.
planning:
  plans_for: the automation modules and the transport robot
  rules:
  - A workpiece leaves the Warehouse Cell on conveyors into the station next to it; between any other two stations, and to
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
    task: retrieve a 'black metal cube' from the warehouse cell
  - module: inspection_station
    task: inspect the workpiece and load the workpiece on transport robot
  - module: robot
    task: load the workpiece from Inspection Station and transport it to Paint Cell
  - module: painting_station
    task: 'paint the workpiece with the parameter {''color'': ''blue'', ''mode'': ''stripe''}'
  - module: cnc_station
    task: 'process the workpiece with the parameter {''material'': ''Metal'', ''processing'': ''Milling'', ''spindle_rpm'':
      1200, ''cutting_depth'': 1.0, ''cutting_length'': 12}'
  - module: robot
    task: load the workpiece from Lathe Cell and transport it to user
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
