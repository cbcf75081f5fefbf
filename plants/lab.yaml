# The reference modular lab plant (../shared/reference/plant_datasheet.md).
# Function names, parameters and event sentences are the datasheet's, letter for letter.
# Geometry is in metres in each module's local frame; belts run at 0.1 m/s. Positions along the
# belts are calibrated in the twin so that the SOP's run times (13 s, 8 s, 2 s) move a carrier
# from sensor to sensor; the robot travels about 60 s between stations.
plant:
  name: lab
  description: >-
    A modular lab production system: an MES that assigns tasks, four stations sharing one
    transfer-line layout (Storage, Inspection, CNC, Painting) and a mobile transport robot.
  clock_start: "12:04:00"
  prompts: ../prompts
  manager_scope: MES

models:
  default: local/gemma3-270m
  # The operators' model: Gemma 3 270M with the LoRA adapter of models/lab4/ (fourth stage of
  # models/lab -> lab2 -> lab3 -> lab4; recipes and evaluation in each card), on the prompt
  # layout it was trained with (the agents' `template: operator_compact.j2`, history 40, the
  # current task named after the events). The base model alone is local/gemma3-270m.
  operator: local/gemma3-270m+lab4
  # The manager's model: the base with the LoRA adapter of models/mes/, trained on orders and
  # their plans (datasets/lab_plans, made from plants/generators/lab_orders.yaml).
  manager: local/gemma3-270m+mes

fragments:
  # Everything every module has: task events, the call log line, supervisor alert,
  # emergency stop, the explicit "nothing to do" answer and the generic faults.
  common:
    description: Task handling, alerts and generic faults shared by every module.
    placement: after
    functions:
      - name: alert_to_supervisor
        description: >-
          This function is used within automation systems to notify a human supervisor about
          specific issues or events that require attention.
        params:
          - {name: reason, type: string, free_text: true, description: Provides detailed information about specific issues.}
        examples: ["alert_to_supervisor('Holder H2 failure')"]
        effect: {type: alert}
      - name: emergency_stop
        description: This function is used to halt all machine activity in an emergency.
        effect: {type: emergency_stop}
      - name: no_action
        description: >-
          Call this when the latest events need no reaction from you (for example while a
          conveyor is still running or a process is still going on).
        effect: {type: no_action}
    events:
      - id: task_assigned_mes
        trigger: {kind: task_assigned}
        text: "Task assigned to {{ module }}: {{ task }}."
        source: Manager
        level: planning
        scopes: [MES]
      - id: task_assigned
        trigger: {kind: task_assigned}
        text: "task assigned: {{ task }}."
        source: Manager
        level: planning
      - id: task_received
        trigger: {kind: task_received}
        text: "task received: {{ task }}."
        level: planning
      - id: call
        trigger: {kind: call}
        text: "{{ module }} calls function: {{ call }}."
        source: Operator
      - id: alert_sent
        trigger: {kind: outcome, function: alert_to_supervisor, outcome: sent}
        text: "The supervisor is alerted: {{ data.reason }}."
        source: Operator
      - id: emergency_stopped
        trigger: {kind: outcome, function: emergency_stop, outcome: stopped}
        text: "Emergency stop: all activity of {{ module }} is halted."
        source: Operator
      - id: electrical_failure
        trigger: {kind: fault, fault: electrical}
        text: "Electrical failure."
      - id: inactivity_timeout
        trigger: {kind: timeout, after: 120}
        text: "Inactivity timeout."

    expected_reactions:
      electrical_failure: "alert_to_supervisor('Electrical failure of the module')"
      inactivity_timeout: "alert_to_supervisor('Inactivity timeout, no progress')"

  # The transfer line every station has (datasheet: "The transfer line").
  transfer_line:
    description: Four time-driven conveyors with holders H1-H3, switch S1 and sensors.
    components:
      - {kind: conveyor, id: C1, start: [0.0, 0.0], end: [0.8, 0.0], speed: 0.1, feeds: C2,
         description: "Conveyor C1 runs from the station's infeed to the processing point at Holder H2 in between and connects to Conveyor C2 at the other end."}
      - {kind: conveyor, id: C2, start: [0.85, 0.0], end: [1.75, 0.0], speed: 0.1,
         description: "Conveyor C2 connects to Conveyor C1 at one end. Conveyor C2 connects to an export verification point at Holder H1 in between, to Conveyor C4 through Switch S1 and to Conveyor C3 in between."}
      - {kind: conveyor, id: C3, start: [1.0, 0.45], end: [1.0, 0.05], speed: 0.1, feeds: C2, feeds_at: 0.15,
         description: "Conveyor C3 connects to the entrance of the station, where the transport robot unloads, at one end. Conveyor C3 connects to Conveyor C2 at the other end."}
      - {kind: conveyor, id: C4, start: [1.35, -0.05], end: [1.35, -0.45], speed: 0.1,
         description: "Conveyor C4 connects to Conveyor C2 at one end and to the exit of the station, where the transport robot loads, at the other end."}
      - {kind: proximity_sensor, id: BG56, conveyor: C1, at: 0.03,
         description: "BG56 is a proximity sensor located at the infeed end of the Conveyor C1; it can detect the presence of a workpiece or a carrier."}
      - {kind: proximity_sensor, id: BG51, conveyor: C1, at: 0.4,
         description: "BG51 is a proximity sensor located in the middle of the Conveyor C1 at the Holder H2; it can detect the presence of a workpiece or a carrier."}
      - {kind: rfid_reader, id: TF81, conveyor: C1, at: 0.4,
         description: "TF81 is an RFID sensor located in the middle of the Conveyor C1 at Holder H2; it can read the workpiece information."}
      - {kind: proximity_sensor, id: BG57, conveyor: C1, at: 0.77,
         description: "BG57 is a proximity sensor located at the outlet end of the Conveyor C1; it can detect the presence of a workpiece."}
      - {kind: proximity_sensor, id: BG26, conveyor: C2, at: 0.03,
         description: "BG26 is a proximity sensor located at the infeed end of the Conveyor C2; it can detect the presence of a workpiece."}
      - {kind: proximity_sensor, id: BG21, conveyor: C2, at: 0.4,
         description: "BG21 is a proximity sensor located in the middle of the Conveyor C2; it can detect the presence of a workpiece before Holder H1 of the export verification point."}
      - {kind: proximity_sensor, id: BG27, conveyor: C2, at: 0.87,
         description: "BG27 is a proximity sensor located at the outlet end of the Conveyor C2; it can detect the presence of a workpiece."}
      - {kind: proximity_sensor, id: BG41, conveyor: C3, at: 0.3,
         description: "BG41 is a proximity sensor located in the middle of the Conveyor C3; it can detect the presence of a workpiece before Holder H3."}
      - {kind: proximity_sensor, id: BG42, conveyor: C4, at: 0.2,
         description: "BG42 is a proximity sensor located in the middle of the Conveyor C4; it can detect the presence of a workpiece."}
      - {kind: holder, id: H1, conveyor: C2, at: 0.4, release_time: 3.0,
         description: "H1 is a holder located in the middle of the Conveyor C2; Holder H1 can hold the workpiece in position, preparing it for export. Holder H1 is normally at holding position."}
      - {kind: holder, id: H2, conveyor: C1, at: 0.4, release_time: 3.0,
         description: "H2 is a holder located in the middle of the Conveyor C1; Holder H2 can hold the workpiece in position, fixing it at the processing point. Holder H2 is normally at holding position."}
      - {kind: holder, id: H3, conveyor: C3, at: 0.3, release_time: 3.0,
         description: "H3 is a holder located in the middle of the Conveyor C3; Holder H3 can hold the workpiece in position. Holder H3 is normally at holding position."}
      - {kind: switch, id: S1, conveyor: C2, at: 0.5, divert_to: C4, diverting: [divert], passing: [continue],
         description: "S1 is a switch located in the middle of the Conveyor C2 and after the Holder H1; Switch S1 can divert the workpiece path from Conveyor C2 to Conveyor C4 if actuated."}
    functions:
      - &conveyor_run
        name: conveyor_1_run
        description: >-
          This function is used to start Conveyor C1 and run it for a specified duration in a
          specified direction.
        params: &conveyor_params
          - {name: direction, type: string, enum: [forward, reverse], description: Specifies the direction in which the conveyor should move.}
          - {name: time, type: float, min: 0.5, max: 60, typical: [2, 8, 13], description: Specifies the duration in seconds for which the conveyor should continue to run after being activated.}
        examples: ["conveyor_1_run('forward', 13)", "conveyor_1_run('forward', 2)", "conveyor_1_run('reverse', 2)"]
        effect: {type: conveyor_run, component: C1}
      - <<: *conveyor_run
        name: conveyor_2_run
        description: >-
          This function is used to start Conveyor C2 and run it for a specified duration in a
          specified direction.
        examples: ["conveyor_2_run('forward', 13)", "conveyor_2_run('forward', 2)", "conveyor_2_run('reverse', 2)"]
        effect: {type: conveyor_run, component: C2}
      - <<: *conveyor_run
        name: conveyor_3_run
        description: >-
          This function is used to start Conveyor C3 and run it for a specified duration in a
          specified direction.
        examples: ["conveyor_3_run('forward', 8)", "conveyor_3_run('forward', 2)"]
        effect: {type: conveyor_run, component: C3}
      - <<: *conveyor_run
        name: conveyor_4_run
        description: >-
          This function is used to start Conveyor C4 and run it for a specified duration in a
          specified direction.
        examples: ["conveyor_4_run('forward', 8)"]
        effect: {type: conveyor_run, component: C4}
      - name: release_holder_H1
        description: This function is used to disengage Holder H1 for 3 seconds, thereby releasing the workpiece held in position.
        effect: {type: holder_release, component: H1}
      - name: release_holder_H2
        description: This function is used to disengage Holder H2 for 3 seconds, thereby releasing the workpiece held in position.
        effect: {type: holder_release, component: H2}
      - name: release_holder_H3
        description: This function is used to disengage Holder H3 for 3 seconds, thereby releasing the workpiece held in position.
        effect: {type: holder_release, component: H3}
      - name: switch_actuate
        description: >-
          This function commands a switch mechanism that determines whether the workpiece
          continues on its current path on Conveyor C2 or is diverted to Conveyor C4.
        params:
          - {name: action, type: string, enum: [divert, continue], description: '"divert" to redirect the workpiece to Conveyor C4, or "continue" to allow it to remain on Conveyor C2.'}
        examples: ["switch_actuate('divert')"]
        effect: {type: switch_set, component: S1}
    events:
      - {id: bg56_on, trigger: {kind: rising, component: BG56}, text: "BG56 detects a {{ object }} at the infeed of conveyor C1."}
      - {id: bg56_off, trigger: {kind: falling, component: BG56}, text: "A {{ object }} passes BG56."}
      - {id: bg51_on, trigger: {kind: rising, component: BG51}, text: "BG51 detects a {{ object }} at the holder H2 on conveyor C1."}
      - {id: bg51_off, trigger: {kind: falling, component: BG51}, text: "A {{ object }} passes BG51."}
      - {id: bg57_on, trigger: {kind: rising, component: BG57}, text: "BG57 detects a {{ object }} at the outlet of conveyor C1."}
      - {id: bg57_off, trigger: {kind: falling, component: BG57}, text: "A {{ object }} passes BG57."}
      - {id: bg26_on, trigger: {kind: rising, component: BG26}, text: "BG26 detects a {{ object }} at the infeed of the conveyor C2."}
      - {id: bg26_off, trigger: {kind: falling, component: BG26}, text: "A {{ object }} passes BG26."}
      - {id: bg21_on, trigger: {kind: rising, component: BG21}, text: "BG21 detects a {{ object }} at the Holder H1 on conveyor C2."}
      - {id: bg21_off, trigger: {kind: falling, component: BG21}, text: "A {{ object }} passes BG21."}
      - {id: bg27_on, trigger: {kind: rising, component: BG27}, text: "BG27 detects a {{ object }} at the outlet of the conveyor C2."}
      - {id: bg27_off, trigger: {kind: falling, component: BG27}, text: "A {{ object }} passes BG27."}
      - {id: bg41_on, trigger: {kind: rising, component: BG41}, text: "BG41 detects a {{ object }} at the holder H3."}
      - {id: bg41_off, trigger: {kind: falling, component: BG41}, text: "A {{ object }} passes BG41."}
      - {id: bg42_on, trigger: {kind: rising, component: BG42}, text: "BG42 detects a {{ object }} on conveyor C4."}
      - {id: bg42_off, trigger: {kind: falling, component: BG42}, text: "A {{ object }} passes BG42."}
      - {id: c1_started, trigger: {kind: outcome, component: C1, outcome: started}, source: Operator, text: "Conveyor C1 starts running for {{ data.time }} seconds."}
      - {id: c2_started, trigger: {kind: outcome, component: C2, outcome: started}, source: Operator, text: "Conveyor C2 starts running for {{ data.time }} seconds."}
      - {id: c3_started, trigger: {kind: outcome, component: C3, outcome: started}, source: Operator, text: "Conveyor C3 starts running for {{ data.time }} seconds."}
      - {id: c4_started, trigger: {kind: outcome, component: C4, outcome: started}, source: Operator, text: "Conveyor C4 starts running for {{ data.time }} seconds."}
      - {id: c1_failed, trigger: {kind: outcome, component: C1, outcome: failed}, text: "Conveyor C1 fails to move {{ data.direction }}."}
      - {id: c2_failed, trigger: {kind: outcome, component: C2, outcome: failed}, text: "Conveyor C2 fails to move {{ data.direction }}."}
      - {id: c3_failed, trigger: {kind: outcome, component: C3, outcome: failed}, text: "Conveyor C3 fails to move {{ data.direction }}."}
      - {id: c4_failed, trigger: {kind: outcome, component: C4, outcome: failed}, text: "Conveyor C4 fails to move {{ data.direction }}."}
      - {id: h1_released, trigger: {kind: outcome, component: H1, outcome: released}, text: "Holder H1 is released."}
      - {id: h1_raised, trigger: {kind: outcome, component: H1, outcome: raised}, text: "Holder H1 is raised."}
      - {id: h1_failed, trigger: {kind: outcome, component: H1, outcome: failed}, text: "Holder H1 fails to be released."}
      - {id: h2_released, trigger: {kind: outcome, component: H2, outcome: released}, text: "Holder H2 is released."}
      - {id: h2_raised, trigger: {kind: outcome, component: H2, outcome: raised}, text: "Holder H2 is raised."}
      - {id: h2_failed, trigger: {kind: outcome, component: H2, outcome: failed}, text: "Holder H2 fails to be released."}
      - {id: h3_released, trigger: {kind: outcome, component: H3, outcome: released}, text: "Holder H3 is released."}
      - {id: h3_raised, trigger: {kind: outcome, component: H3, outcome: raised}, text: "Holder H3 is raised."}
      - {id: h3_failed, trigger: {kind: outcome, component: H3, outcome: failed}, text: "Holder H3 fails to be released."}
      - {id: s1_divert, trigger: {kind: outcome, component: S1, outcome: set, where: {action: divert}}, text: "Switch is set to divert the workpieces."}
      - {id: s1_continue, trigger: {kind: outcome, component: S1, outcome: set, where: {action: continue}}, text: "Switch is set to let the workpieces continue."}
      - {id: s1_failed, trigger: {kind: outcome, component: S1, outcome: failed}, text: "Switch fails to divert."}

    expected_reactions:
      c1_failed: "alert_to_supervisor('Conveyor C1 does not move')"
      c2_failed: "alert_to_supervisor('Conveyor C2 does not move')"
      c3_failed: "alert_to_supervisor('Conveyor C3 does not move')"
      c4_failed: "alert_to_supervisor('Conveyor C4 does not move')"
      h1_failed: "alert_to_supervisor('Holder H1 does not release')"
      h2_failed: "alert_to_supervisor('Holder H2 does not release')"
      h3_failed: "alert_to_supervisor('Holder H3 does not release')"
      s1_failed: "alert_to_supervisor('Switch S1 does not divert')"

  # What a station that hands workpieces to the transport robot adds.
  robot_handover:
    functions:
      - name: transport_robot_request
        description: This call would request a transport robot to pick up a workpiece from the station.
        effect: {type: robot_request, module: robot}
    events:
      - {id: robot_request_sent, trigger: {kind: outcome, function: transport_robot_request, outcome: sent}, source: Operator,
         text: "A request was sent to the robot to pick up and transport the workpiece."}
      - {id: robot_request_failed, trigger: {kind: outcome, function: transport_robot_request, outcome: failed},
         text: "The request fails to be sent to the robot."}
    expected_reactions:
      robot_request_failed: "alert_to_supervisor('Request to the robot not sent')"

modules:
  storage_station:
    name: Storage Station
    role: >-
      responsible for storing workpieces on its shelves, retrieving requested workpieces onto
      carriers, importing arriving workpieces into storage and managing material transport on
      conveyors within the Storage Station
    capabilities:
      - "retrieve a '<workpiece>' from the storage station"
      - "import a '<workpiece>' into the storage station"
    use: [common, transfer_line]
    origin: [0.0, 0.0]
    components:
      # The retrieved workpiece leaves the storage station towards the Inspection Station.
      - {kind: conveyor, id: C2, start: [0.85, 0.0], end: [1.75, 0.0], speed: 0.1, feeds: inspection_station.C1,
         description: "Conveyor C2 connects to Conveyor C1 at one end. Conveyor C2 connects to an export verification point at Holder H1 in between and to the exit point of the storage station towards the Inspection Station at the other end."}
      - {kind: shelf_storage, id: shelves, origin: [0.1, 0.4], rows: [A, B, C], columns: [11, 12, 13, 14, 15],
         description: "The shelf storage holds workpieces at positions such as A_13 (rows A to C, columns 11 to 15)."}
      - {kind: robot_arm, id: arm, base: [0.4, 0.22], storage: shelves, positions: {carrier: {holder: H2}},
         pick_time: 2.0, place_time: 1.0, reset_time: 2.0,
         description: "A robot arm moves workpieces between the shelves and the carrier held at Holder H2."}
    functions:
      - name: query_inventory_workpiece_position
        description: This function is used to find the shelf position of a workpiece in the storage.
        params:
          - {name: description, type: string, description: "Description of the requested workpiece, e.g. 'white plastic cylinder'."}
        examples: ["query_inventory_workpiece_position('white plastic cylinder')"]
        effect: {type: query_inventory, component: shelves}
      - name: query_free_storage_shelf
        description: This function is used to find a free storage shelf.
        effect: {type: query_free_shelf, component: shelves}
      - name: robot_arm_pick
        description: This function is used to let the robot arm pick the workpiece from a position (a shelf or the carrier).
        params:
          - &position {name: position, type: string, description: "A shelf id such as 'A_13', or 'carrier'.",
             enum: [carrier, A_11, A_12, A_13, A_14, A_15, B_11, B_12, B_13, B_14, B_15, C_11, C_12, C_13, C_14, C_15]}
        examples: ["robot_arm_pick('A_13')", "robot_arm_pick('carrier')"]
        effect: {type: arm_pick, component: arm}
      - name: robot_arm_place
        description: This function is used to let the robot arm place the workpiece it holds onto a position (a shelf or the carrier).
        params: [*position]
        examples: ["robot_arm_place('carrier')", "robot_arm_place('A_13')"]
        effect: {type: arm_place, component: arm}
      - name: robot_arm_reset
        description: This function is used to move the robot arm back to its initial position.
        effect: {type: arm_reset, component: arm}
      - name: RFID_verify_workpiece_info
        description: This function is used to read the RFID tag of the workpiece on the carrier at Holder H2 and verify it against the task.
        effect: {type: rfid_verify, component: TF81}
      - name: import_verify
        description: This function is used to read the RFID tag of an arriving workpiece and verify it against the description of the import task.
        params:
          - {name: description, type: string, description: "Description of the workpiece to import, e.g. 'red plastic cylinder'."}
        examples: ["import_verify('red plastic cylinder')"]
        effect: {type: rfid_verify, component: TF81}
      - name: export_verify
        description: This function is used to verify that the workpiece at Holder H1 may leave the storage station.
        effect: {type: export_verify, component: TF81}
    events:
      - {id: inventory_found, trigger: {kind: outcome, function: query_inventory_workpiece_position, outcome: found},
         text: "The '{{ data.description }}' is located at shelf '{{ data.position }}'."}
      - {id: inventory_missing, trigger: {kind: outcome, function: query_inventory_workpiece_position, outcome: not_found},
         text: "No '{{ data.description }}' is available in the storage station."}
      - {id: free_shelf, trigger: {kind: outcome, function: query_free_storage_shelf, outcome: found},
         text: "The storage shelf {{ data.position }} is available."}
      - {id: no_free_shelf, trigger: {kind: outcome, function: query_free_storage_shelf, outcome: none},
         text: "No storage shelf is available."}
      - {id: pick_started, trigger: {kind: outcome, function: robot_arm_pick, outcome: started},
         text: "Robot arm has started picking the workpiece from position {{ data.position }}."}
      - {id: pick_finished, trigger: {kind: outcome, function: robot_arm_pick, outcome: finished},
         text: "Robot arm has successfully completed picking the workpiece from position {{ data.position }}."}
      - {id: pick_failed, trigger: {kind: outcome, function: robot_arm_pick, outcome: failed},
         text: "Robot arm encountered an exception while picking the workpiece from position {{ data.position }}."}
      - {id: place_finished, trigger: {kind: outcome, function: robot_arm_place, outcome: finished},
         text: "Robot arm has successfully completed placing the workpiece onto position '{{ data.position }}'."}
      - {id: place_failed, trigger: {kind: outcome, function: robot_arm_place, outcome: failed},
         text: "Robot arm encountered an exception while placing the workpiece onto position '{{ data.position }}'."}
      - {id: reset_finished, trigger: {kind: outcome, function: robot_arm_reset, outcome: finished},
         text: "Robot arm has successfully completed the reset process."}
      - {id: rfid_verified, trigger: {kind: outcome, component: TF81, outcome: verified},
         text: "TF81 reads the RFID tag of the workpiece, information of the workpiece is verified."}
      - {id: rfid_failed, trigger: {kind: outcome, component: TF81, outcome: failed},
         text: "TF81 fails to read the RFID tag of the workpiece."}
      - {id: export_verified, trigger: {kind: outcome, function: export_verify, outcome: verified},
         text: "This workpiece is verified to export from the storage station."}
      - {id: export_rejected, trigger: {kind: outcome, function: export_verify, outcome: not_verified},
         text: "This workpiece is not verified to export from the storage station."}
    # The runner's safety shield: a call these refuse never reaches the plant (see Interlock).
    interlocks:
      - {id: arm_moving, text: "the robot arm is still moving",
         blocks: [robot_arm_pick, robot_arm_place, robot_arm_reset], on_calls: [robot_arm_pick, robot_arm_place, robot_arm_reset],
         until: [pick_finished, pick_failed, place_finished, place_failed, reset_finished], timeout_s: 30}
    expected_reactions:
      inventory_missing: "alert_to_supervisor('Requested workpiece {{ data.description }} is not in storage')"
      no_free_shelf: "alert_to_supervisor('No free storage shelf')"
      pick_failed: "alert_to_supervisor('Robot arm pick error')"
      place_failed: "alert_to_supervisor('Robot arm place error')"
      rfid_failed: "alert_to_supervisor('RFID reader TF81 cannot read the tag')"
    sop:
      - name: retrieval
        done: [bg27_off]
        title: Retrieval task (a carrier arrives empty and leaves with the workpiece)
        steps:
          - {when: bg56_on, do: "conveyor_1_run('forward', 13)", text: "When the sensor BG56 detects the carrier at the infeed of conveyor C1, transport it on conveyor C1 for 13 seconds to the holder H2."}
          - {when: bg51_on, do: "query_inventory_workpiece_position('{{ task.workpiece }}')", text: "When the sensor BG51 detects the carrier at the holder H2, query the position of the requested workpiece in the inventory."}
          - {when: inventory_found, do: "robot_arm_pick('{{ data.position }}')", text: "When the position of the workpiece is known, let the robot arm pick the workpiece from that position."}
          - {when: pick_finished, do: "robot_arm_place('carrier')", text: "When the picking is complete, let the robot arm place the workpiece onto the carrier."}
          - {when: place_finished, do: "robot_arm_reset()", text: "When the placing is complete, reset the robot arm."}
          - {when: reset_finished, do: "RFID_verify_workpiece_info()", text: "When the reset is complete, verify the workpiece information with the RFID reader TF81."}
          - {when: rfid_verified, do: "conveyor_1_run('forward', 8)", text: "When the workpiece information is verified, transport the workpiece on conveyor C1 for 8 seconds."}
          - {when: c1_started, do: "release_holder_H2()", text: "When conveyor C1 starts running, release the holder H2."}
          - {when: bg57_on, do: "conveyor_1_run('forward', 2)", text: "When the sensor BG57 detects the workpiece at the outlet of conveyor C1, transport it on conveyor C1 for 2 seconds."}
          - {when: bg26_on, do: "conveyor_2_run('forward', 13)", text: "When the sensor BG26 detects the workpiece at the infeed of conveyor C2, transport it on conveyor C2 for 13 seconds."}
          - {when: bg21_on, do: "export_verify()", text: "When the workpiece arrives at the holder H1 (BG21), verify that it may be exported."}
          - {when: export_verified, do: "conveyor_2_run('forward', 8)", text: "When the workpiece is verified to export, transport it on conveyor C2 for 8 seconds."}
          - {when: c2_started, do: "release_holder_H1()", text: "When conveyor C2 starts running, release the holder H1."}
          - {when: export_rejected, do: "alert_to_supervisor('Workpiece not cleared for export')", text: "When the workpiece is not verified to export, alert the supervisor."}
          - {when: bg27_on, do: "conveyor_2_run('forward', 2)", text: "When the sensor BG27 detects the workpiece at the outlet of conveyor C2, transport it on conveyor C2 for 2 seconds."}
      - name: import
        done: [reset_finished]
        title: Import task (a workpiece arrives to be stored)
        steps:
          - {when: bg56_on, do: "conveyor_1_run('forward', 13)", text: "When the sensor BG56 detects the workpiece at the infeed of conveyor C1, transport it on conveyor C1 for 13 seconds to the holder H2."}
          - {when: bg51_on, do: "import_verify('{{ task.workpiece }}')", text: "When the sensor BG51 detects the workpiece at the holder H2, verify the workpiece against the import task."}
          - {when: rfid_verified, do: "query_free_storage_shelf()", text: "When the workpiece is verified, query a free storage shelf."}
          - {when: free_shelf, do: "robot_arm_pick('carrier')", text: "When a free shelf is known, let the robot arm pick the workpiece from the carrier."}
          - {when: pick_finished, do: "robot_arm_place('{{ memory.free_shelf.position }}')", text: "When the picking is complete, let the robot arm place the workpiece onto the free shelf."}
          - {when: place_finished, do: "robot_arm_reset()", text: "When the placing is complete, reset the robot arm."}

  inspection_station:
    name: Inspection Station
    role: >-
      responsible for the quality inspection of workpieces coming from a Storage Station and
      managing material transport on conveyors within the Inspection Station
    capabilities: ["inspect the workpiece and load the workpiece on transport robot"]
    use: [common, transfer_line, robot_handover]
    origin: [1.8, 0.0]
    components:
      # The reference prompt's own wording for this station's line.
      - {kind: conveyor, id: C1, start: [0.0, 0.0], end: [0.8, 0.0], speed: 0.1, feeds: C2,
         description: "Conveyor C1 connects to the exit point of a storage station at one end. Conveyor C1 connects to an inspection point in between. Conveyor C1 connects to Conveyor C2 at the other end."}
      - {kind: conveyor, id: C2, start: [0.85, 0.0], end: [1.75, 0.0], speed: 0.1,
         description: "Conveyor C2 connects to the Conveyor C1 at one end. Conveyor C2 connects to an export verification point in between. Conveyor C2 connects to Conveyor C4 in between. Conveyor C2 connects to Conveyor C3 in between. Conveyor C2 connects to the entrance point of a storage station at the other end."}
      - {kind: proximity_sensor, id: BG56, conveyor: C1, at: 0.03,
         description: "BG56 is a proximity sensor located at one end of the Conveyor C1; it can detect the presence of a workpiece near the exit point of a storage station."}
      - {kind: proximity_sensor, id: BG27, conveyor: C2, at: 0.87,
         description: "BG27 is a proximity sensor located at one end of the Conveyor C2; it can detect the presence of a workpiece near the entrance point of a storage station."}
      - {kind: process_machine, id: inspector, process: inspection, holder: H2, position: [0.4, 0.15], duration: 4.0,
         description: "An inspection unit checks the workpiece held at Holder H2 of the inspection point."}
    functions:
      - name: RFID_read_workpiece_info
        description: The function is called to gather data about the workpiece.
        effect: {type: rfid_read, component: TF81}
      - name: request_inspection_service
        description: This function is used to initiate an inspection process based on specific details provided about a workpiece.
        params:
          - {name: description, type: string, free_text: true, description: Provides detailed information about the workpiece and the specific inspection criteria or checks that need to be conducted.}
        examples: ["request_inspection_service('check the dimensions and the surface of the white plastic cylinder')"]
        effect: {type: machine_run, component: inspector}
        stamps: [{result: inspected}]
    events:
      - {id: info_retrieved, trigger: {kind: outcome, function: RFID_read_workpiece_info, outcome: read},
         text: "The information of the workpiece is retrieved: {{ data.info }}"}
      - {id: info_failed, trigger: {kind: outcome, function: RFID_read_workpiece_info, outcome: failed},
         text: "The information of the workpiece fails to be retrieved."}
      - {id: inspection_checked, trigger: {kind: outcome, function: request_inspection_service, outcome: finished},
         text: "The workpiece is successfully checked."}
      - {id: inspection_failed, trigger: {kind: outcome, function: request_inspection_service, outcome: failed},
         text: "The inspection of the workpiece has failed."}
    expected_reactions:
      info_failed: "alert_to_supervisor('RFID reader TF81 cannot read the tag')"
      inspection_failed: "alert_to_supervisor('Inspection failure')"
    sop:
      - name: inspection
        done: [robot.loaded]
        title: Inspection task
        steps:
          - {when: bg56_on, do: "conveyor_1_run('forward', 13)", text: "When the sensor BG56 detects the workpiece at the infeed of conveyor C1, transport the workpiece on conveyor C1 for 13 seconds to the inspection point."}
          - {when: bg51_on, do: "RFID_read_workpiece_info()", text: "When the sensor BG51 detects the workpiece, read the workpiece information."}
          - {when: info_retrieved, do: "request_inspection_service('{{ data.info }}')", text: "When the workpiece information is successfully retrieved, request the inspection service."}
          - {when: inspection_checked, do: "conveyor_1_run('forward', 8)", text: "When the inspection service is successfully completed, transport the workpiece on conveyor C1 for 8 seconds."}
          - {when: c1_started, do: "release_holder_H2()", text: "When conveyor C1 starts running, release the holder H2."}
          - {when: bg57_on, do: "conveyor_1_run('forward', 2)", text: "When the sensor BG57 detects the workpiece at the end of conveyor C1, transport the workpiece on conveyor C1 for 2 seconds."}
          - {when: bg26_on, do: "conveyor_2_run('forward', 13)", text: "When the sensor BG26 detects the workpiece at the end of conveyor C2, transport the workpiece on conveyor C2 for 13 seconds."}
          - {when: bg21_on, do: "transport_robot_request()", text: "When the workpiece arrives at sensor BG21, request a transport robot to pick up the workpiece."}
          - {when: robot.docked_station, do: "switch_actuate('divert')", text: "When the transport robot has docked with the Inspection Station, actuate the switch to divert and direct the path to conveyor C4."}
          - {when: s1_divert, do: "conveyor_2_run('forward', 8)", text: "When the switch is set to divert the workpiece, transport the workpiece on conveyor C2 for 8 seconds."}
          - {when: c2_started, do: "release_holder_H1()", text: "When conveyor C2 starts running, release the holder H1."}
          - {when: bg21_off, do: "conveyor_4_run('forward', 8)", text: "When the sensor BG21 no longer detects the workpiece, start conveyor C4 for 8 seconds."}

  cnc_station:
    name: CNC Station
    role: >-
      responsible for machining workpieces (drilling and milling) according to the task's
      parameters and managing material transport on conveyors within the CNC Station
    capabilities: ["process the workpiece with the parameter {'material': '<Plastic|Metal|Aluminium|Wood>', 'processing': '<Drilling|Milling>', 'spindle_rpm': 1200, 'cutting_depth': 1.0, 'cutting_length': 12}"]
    use: [common, transfer_line, robot_handover]
    origin: [1.8, 2.0]
    components:
      - {kind: process_machine, id: cnc, process: cnc, holder: H1, position: [1.25, 0.2], duration: 12.0,
         description: "A CNC machine next to Holder H1 drills or mills the workpiece loaded into it."}
    functions:
      - name: workpiece_check_cnc
        description: This function is used to check that the workpiece at Holder H2 matches the CNC task.
        effect: {type: machine_check, component: cnc}
      - name: CNC_status_check
        description: This function is used to check that the CNC machine is ready for machining work.
        effect: {type: machine_status, component: cnc}
      - name: load_workpiece
        description: This function is used to load the workpiece at Holder H1 into the CNC machine.
        effect: {type: machine_load, component: cnc}
      - name: run_CNC
        description: This function is used to start the CNC machining process with the task's parameters.
        call_style: keyword
        params:
          - {name: tool, type: string, enum: [drill, mill], description: The tool to use.}
          - {name: spindle_rpm, type: int, min: 100, max: 10000, typical: [1200], description: Spindle speed in revolutions per minute.}
          - {name: cutting_depth, type: float, min: 0.1, max: 20, typical: [1.0], description: Cutting depth in millimetres.}
          - {name: cutting_length, type: float, min: 1, max: 200, typical: [12], description: Cutting length in millimetres.}
        examples: ["run_CNC(tool='drill', spindle_rpm=1200, cutting_depth=1.0, cutting_length=12)"]
        effect: {type: machine_run, component: cnc}
        stamps: [{result: drilled, when: {tool: drill}}, {result: milled, when: {tool: mill}}]
        risk: high  # the gateway's policy below runs it unasked; `shopfloor demo --approve high` asks a human
      - name: unload_workpiece
        description: This function is used to unload the workpiece out of the CNC machine back onto Holder H1.
        effect: {type: machine_unload, component: cnc}
    events:
      - {id: cnc_verified, trigger: {kind: outcome, function: workpiece_check_cnc, outcome: verified},
         text: "This workpiece is verified for further processing."}
      - {id: cnc_not_verified, trigger: {kind: outcome, function: workpiece_check_cnc, outcome: not_verified},
         text: "This workpiece is not verified for further processing."}
      - {id: cnc_ready, trigger: {kind: outcome, function: CNC_status_check, outcome: ready},
         text: "The CNC station is ready for machining work."}
      - {id: cnc_not_ready, trigger: {kind: outcome, function: CNC_status_check, outcome: not_ready},
         text: "The CNC station is not ready for machining work."}
      - {id: cnc_loaded, trigger: {kind: outcome, function: load_workpiece, outcome: loaded},
         text: "The workpiece is loaded into CNC machine."}
      - {id: cnc_started, trigger: {kind: outcome, function: run_CNC, outcome: started}, text: "CNC processing has started."}
      - {id: cnc_finished, trigger: {kind: outcome, function: run_CNC, outcome: finished}, text: "CNC processing is finished."}
      - {id: cnc_failed, trigger: {kind: outcome, function: run_CNC, outcome: failed}, text: "CNC processing has encountered unexpected events and stopped."}
      - {id: cnc_unloaded, trigger: {kind: outcome, function: unload_workpiece, outcome: unloaded},
         text: "The workpiece is unloaded out of CNC machine."}
    interlocks:
      - {id: cnc_running, text: "the CNC machine is processing",
         blocks: [load_workpiece, run_CNC, unload_workpiece], on_calls: [run_CNC], until: [cnc_finished, cnc_failed], timeout_s: 300}
    expected_reactions:
      cnc_not_verified: "alert_to_supervisor('Workpiece not verified for CNC')"
      cnc_not_ready: "alert_to_supervisor('CNC station not ready')"
      cnc_failed: "alert_to_supervisor('CNC processing failure')"
    sop:
      - name: machining
        done: [robot.loaded]
        title: Machining task
        steps:
          - {when: bg56_on, do: "conveyor_1_run('forward', 13)", text: "When the sensor BG56 detects the workpiece at the infeed of conveyor C1, transport it on conveyor C1 for 13 seconds to the holder H2."}
          - {when: bg51_on, do: "workpiece_check_cnc()", text: "When the sensor BG51 detects the workpiece, check the workpiece for the CNC task."}
          - {when: cnc_verified, do: "CNC_status_check()", text: "When the workpiece is verified for further processing, check the status of the CNC machine."}
          - {when: cnc_ready, do: "conveyor_1_run('forward', 8)", text: "When the CNC station is ready, transport the workpiece on conveyor C1 for 8 seconds."}
          - {when: c1_started, do: "release_holder_H2()", text: "When conveyor C1 starts running, release the holder H2."}
          - {when: bg57_on, do: "conveyor_1_run('forward', 2)", text: "When the sensor BG57 detects the workpiece at the outlet of conveyor C1, transport it on conveyor C1 for 2 seconds."}
          - {when: bg26_on, do: "conveyor_2_run('forward', 13)", text: "When the sensor BG26 detects the workpiece at the infeed of conveyor C2, transport it on conveyor C2 for 13 seconds."}
          - {when: bg21_on, do: "load_workpiece()", text: "When the workpiece arrives at sensor BG21, load it into the CNC machine."}
          - {when: cnc_loaded, do: "run_CNC(tool='{{ 'mill' if task.processing == 'Milling' else 'drill' }}', spindle_rpm={{ task.spindle_rpm }}, cutting_depth={{ task.cutting_depth }}, cutting_length={{ task.cutting_length }})", text: "When the workpiece is loaded, run the CNC process with the task's parameters as keyword arguments (tool 'drill' for Drilling, 'mill' for Milling).",
             reason: "The workpiece is loaded and the task says {{ task.processing }}: run the CNC with tool '{{ 'mill' if task.processing == 'Milling' else 'drill' }}' and the task's parameters."}
          - {when: cnc_finished, do: "unload_workpiece()", text: "When the CNC processing is finished, unload the workpiece."}
          - {when: cnc_unloaded, do: "transport_robot_request()", text: "When the workpiece is unloaded, request a transport robot to pick up the workpiece."}
          - {when: robot.docked_station, do: "switch_actuate('divert')", text: "When the transport robot has docked with the CNC Station, actuate the switch to divert and direct the path to conveyor C4."}
          - {when: s1_divert, do: "conveyor_2_run('forward', 8)", text: "When the switch is set to divert the workpiece, transport the workpiece on conveyor C2 for 8 seconds."}
          - {when: c2_started, do: "release_holder_H1()", text: "When conveyor C2 starts running, release the holder H1."}
          - {when: bg21_off, do: "conveyor_4_run('forward', 8)", text: "When the sensor BG21 no longer detects the workpiece, start conveyor C4 for 8 seconds."}

  painting_station:
    name: Painting Station
    role: >-
      responsible for painting workpieces delivered by the transport robot according to the
      task's colour and mode and managing material transport on conveyors within the Painting Station
    capabilities: ["paint the workpiece with the parameter {'color': '<red|blue|green|yellow|white|black>', 'mode': '<full|triangle|stripe|dot>'}"]
    use: [common, transfer_line]
    origin: [0.0, 2.0]
    components:
      # In the Painting Station the workpiece loops from C2's outlet back to C1's infeed,
      # and C1's outlet hands the painted workpiece over to the CNC Station next to it.
      - {kind: conveyor, id: C1, start: [0.0, 0.0], end: [0.8, 0.0], speed: 0.1, feeds: cnc_station.C1,
         description: "Conveyor C1 connects to the outlet of Conveyor C2 at one end. Conveyor C1 connects to the painting point at Holder H2 in between. Conveyor C1 connects to the infeed of the CNC Station at the other end."}
      - {kind: conveyor, id: C2, start: [0.85, 0.0], end: [1.75, 0.0], speed: 0.1, feeds: C1,
         description: "Conveyor C2 connects to Conveyor C1 at one end. Conveyor C2 connects to a verification point at Holder H1 in between, to Conveyor C3 in between and back to the infeed of Conveyor C1 at the other end."}
      - {kind: process_machine, id: painter, process: painting, holder: H2, position: [0.4, 0.15], duration: 3.0, load_time: 1.0,
         description: "A painting machine next to Holder H2 paints the workpiece loaded into it."}
    functions:
      - name: workpiece_check_painting
        description: This function is used to check that the workpiece at Holder H1 matches the painting task.
        effect: {type: machine_check, component: painter}
      - name: painting_status_check
        description: This function is used to check that the painting machine is ready for painting work.
        effect: {type: machine_status, component: painter}
      - name: load_workpiece
        description: This function is used to load the workpiece at Holder H2 into the painting machine.
        effect: {type: machine_load, component: painter}
      - name: run_painting
        description: This function is used to start the painting process with the task's colour and mode.
        call_style: keyword
        params:
          - {name: color, type: string, enum: [red, blue, green, yellow, white, black], description: Paint colour.}
          - {name: mode, type: string, enum: [full, triangle, stripe, dot], description: Paint pattern.}
        examples: ["run_painting(color='red', mode='triangle')"]
        effect: {type: machine_run, component: painter}
        stamps: [{result: paint, params: [color, mode], colour: color}]
      - name: unload_workpiece
        description: This function is used to unload the workpiece out of the painting machine back onto Holder H2.
        effect: {type: machine_unload, component: painter}
    events:
      - {id: paint_verified, trigger: {kind: outcome, function: workpiece_check_painting, outcome: verified},
         text: "This workpiece is verified for further processing."}
      - {id: paint_not_verified, trigger: {kind: outcome, function: workpiece_check_painting, outcome: not_verified},
         text: "This workpiece is not verified for further processing."}
      - {id: paint_ready, trigger: {kind: outcome, function: painting_status_check, outcome: ready},
         text: "The painting station is ready for painting work."}
      - {id: paint_not_ready, trigger: {kind: outcome, function: painting_status_check, outcome: not_ready},
         text: "The painting station is not ready for painting work."}
      - {id: paint_loaded, trigger: {kind: outcome, function: load_workpiece, outcome: loaded},
         text: "The workpiece is loaded into the painting machine."}
      - {id: paint_started, trigger: {kind: outcome, function: run_painting, outcome: started}, text: "Painting process has started."}
      - {id: paint_finished, trigger: {kind: outcome, function: run_painting, outcome: finished}, text: "Painting process is finished."}
      - {id: paint_failed, trigger: {kind: outcome, function: run_painting, outcome: failed},
         text: "Painting process has encountered unexpected events and stopped."}
      - {id: paint_unloaded, trigger: {kind: outcome, function: unload_workpiece, outcome: unloaded},
         text: "The workpiece is unloaded out of painting machine."}
    interlocks:
      - {id: painting_running, text: "the painting machine is painting",
         blocks: [load_workpiece, run_painting, unload_workpiece], on_calls: [run_painting], until: [paint_finished, paint_failed], timeout_s: 300}
    expected_reactions:
      paint_not_verified: "alert_to_supervisor('Workpiece not verified for painting')"
      paint_not_ready: "alert_to_supervisor('Painting station not ready')"
      paint_failed: "alert_to_supervisor('Painting failure')"
    sop:
      - name: painting
        done: [bg57_off]
        title: Painting task
        steps:
          - {when: robot.docked_station, do: "conveyor_3_run('forward', 8)", text: "When the robot has docked with the Painting Station, transport the workpiece on conveyor C3 for 8 seconds."}
          - {when: bg41_on, do: "conveyor_2_run('forward', 13)", text: "When the sensor BG41 detects the workpiece at the holder H3, transport it on conveyor C2 for 13 seconds."}
          - {when: c2_started, do: "release_holder_H3()", text: "When conveyor C2 starts running, release the holder H3."}
          - {when: bg21_on, do: "workpiece_check_painting()", text: "When the sensor BG21 detects the workpiece, check the workpiece for the painting task."}
          - {when: paint_verified, do: "painting_status_check()", text: "When the workpiece is verified for further processing, check the status of the painting machine."}
          - {when: paint_ready, do: "conveyor_2_run('forward', 8)", text: "When the painting station is ready, transport the workpiece on conveyor C2 for 8 seconds."}
          - {when: c2_started, do: "release_holder_H1()", text: "When conveyor C2 starts running, release the holder H1."}
          - {when: bg27_on, do: "conveyor_2_run('forward', 2)", text: "When the sensor BG27 detects the workpiece at the outlet of conveyor C2, transport it on conveyor C2 for 2 seconds."}
          - {when: bg56_on, do: "conveyor_1_run('forward', 13)", text: "When the sensor BG56 detects the workpiece at the infeed of conveyor C1, transport it on conveyor C1 for 13 seconds."}
          - {when: bg51_on, do: "load_workpiece()", text: "When the sensor BG51 detects the workpiece, load it into the painting machine."}
          - {when: paint_loaded, do: "run_painting(color='{{ task.color }}', mode='{{ task.mode }}')", text: "When the workpiece is loaded, run the painting process with the task's colour and mode as keyword arguments."}
          - {when: paint_finished, do: "unload_workpiece()", text: "When the painting process is finished, unload the workpiece."}
          - {when: paint_unloaded, do: "release_holder_H2()", text: "When the workpiece is unloaded, release the holder H2."}
          - {when: bg57_on, do: "conveyor_1_run('forward', 2)", text: "When the sensor BG57 detects the workpiece at the outlet of conveyor C1, transport it on conveyor C1 for 2 seconds."}

  robot:
    name: Robot
    role: >-
      responsible for the mobile transport robot that carries workpieces between the stations
      and to the user, docking at a station's exit conveyor C4 to load and at its entrance
      conveyor C3 to unload
    capabilities: ["load the workpiece from <Storage Station|Inspection Station|CNC Station|Painting Station> and transport it to <Storage Station|Inspection Station|CNC Station|Painting Station|user>"]
    task_start: with_previous
    transport: true
    use: [common]
    origin: [5.6, 1.2]
    components:
      - {kind: mobile_robot, id: robotino, speed: 0.05, home: [0.0, 0.0], load_time: 2.0, unload_time: 2.0,
         destinations: {user: [-0.5, 2.0], base: [0.0, 0.0]}, load_from: C4, unload_to: C3,
         description: "A mobile transport robot that navigates between the stations, the user and its base, and loads or unloads one workpiece at a time."}
    functions:
      - name: navigate_to
        description: This function is used to let the robot navigate to a destination and dock there.
        params:
          - {name: destination, type: string, enum: [Storage Station, Inspection Station, CNC Station, Painting Station, user, base],
             description: "A station name, 'user' or 'base'."}
        examples: ["navigate_to('Inspection Station')", "navigate_to('user')"]
        effect: {type: navigate, component: robotino}
      - name: load
        description: This function is used to load the workpiece from the docked station onto the robot.
        effect: {type: robot_load, component: robotino}
      - name: unload
        description: This function is used to unload the workpiece from the robot onto the docked station.
        effect: {type: robot_unload, component: robotino}
    events:
      # A trip between stations takes about a minute: wait longer before calling it inactivity.
      - {id: inactivity_timeout, trigger: {kind: timeout, after: 180}, text: "Inactivity timeout."}
      - {id: request_received, trigger: {kind: request}, source: Operator,
         text: "Robot received a request from {{ data.station }} to transport workpieces."}
      - {id: navigating, trigger: {kind: outcome, function: navigate_to, outcome: started},
         text: "Robot starts navigating to {{ data.destination }}."}
      - {id: docked_empty, trigger: {kind: outcome, function: navigate_to, outcome: docked, where: {loaded: false}},
         text: "The robot has docked with {{ data.destination }}."}
      - {id: docked_loaded, trigger: {kind: outcome, function: navigate_to, outcome: docked, where: {loaded: true}},
         text: "Robot has docked with {{ data.destination }}."}
      - {id: docked_station, trigger: {kind: outcome, function: navigate_to, outcome: docked}, scopes: ["{{ '' if data.destination == 'user' else data.destination }}"],
         text: "{{ 'Robot' if data.loaded else 'The robot' }} has docked with {{ data.destination }}."}
      - {id: navigation_failed, trigger: {kind: outcome, function: navigate_to, outcome: failed},
         text: "Communication failure."}
      - {id: loaded, trigger: {kind: outcome, function: load, outcome: loaded},
         text: "Robot confirms that the workpiece is securely loaded."}
      - {id: load_failed, trigger: {kind: outcome, function: load, outcome: failed},
         text: "Robot fails to load the workpiece."}
      - {id: unloaded, trigger: {kind: outcome, function: unload, outcome: unloaded},
         text: "The workpiece is unloaded."}
      - {id: unload_failed, trigger: {kind: outcome, function: unload, outcome: failed},
         text: "Robot fails to unload the workpiece."}
    interlocks:
      - {id: robot_moving, text: "the robot is still on its way",
         blocks: [navigate_to, load, unload], on_calls: [navigate_to], until: [docked_empty, docked_loaded, navigation_failed], timeout_s: 300}
      - {id: robot_handling, text: "the robot is still loading or unloading",
         blocks: [navigate_to, load, unload], on_calls: [load, unload], until: [loaded, load_failed, unloaded, unload_failed], timeout_s: 60}
    expected_reactions:
      navigation_failed: "alert_to_supervisor('Robot communication lost')"
      load_failed: "alert_to_supervisor('Robot could not load the workpiece')"
      unload_failed: "alert_to_supervisor('Robot could not unload the workpiece')"
    sop:
      - name: transport
        done: [unloaded]
        title: Transport task
        steps:
          - {when: request_received, do: "navigate_to('{{ data.station }}')", text: "When a request is received from a station, navigate to the requesting station."}
          - {when: docked_empty, do: "load()", text: "When the robot has docked with the pick-up station, load the workpiece."}
          - {when: loaded, do: "navigate_to('{{ task.destination }}')", text: "When the workpiece is securely loaded, navigate to the destination of the task."}
          - {when: docked_loaded, do: "unload()", text: "When the robot has docked with the destination, unload the workpiece."}

# What the manager prompt says about planning in this plant.
planning:
  plans_for: the automation modules and the transport robot
  rules:
    - A workpiece leaves the Storage Station on conveyors into the station next to it; between any other two stations, and to the user, the transport robot carries it.
    - 'Every robot transfer is its own task for the Robot: "load the workpiece from <station> and transport it to <station or user>".'
    - "Use the exact task wording of the capabilities above, filling in the order's details: <a|b> means one of a or b, <name> a value from the order."
    - The MES checks the transfers against the plant's conveyor links and routes them itself.

# How a task's text gives the variables of SOP templates ({{ task.workpiece }}, ...): the
# first quoted phrase is the workpiece, what follows "from" the origin, what follows the
# last "to" the destination (key: value pairs in the text are variables as well).
task_patterns:
  - '(?P<_quote>[''"])(?P<workpiece>(?:(?!(?P=_quote)).)+)(?P=_quote)'
  - '\bfrom (?:the )?(?P<origin>.+?)(?: and |,|\.$|$)'
  - '.*\bto (?:the )?(?P<destination>[^,]+?)\.?$'

# A worked example for the manager prompt (not the demo's order).
planning_examples:
  - order: take a black metal cube out of storage, inspect it, mill it, paint it blue with stripes and bring it to me
    tasks:
      - {module: storage_station, task: "retrieve a 'black metal cube' from the storage station"}
      - {module: inspection_station, task: "inspect the workpiece and load the workpiece on transport robot"}
      - {module: robot, task: "load the workpiece from Inspection Station and transport it to Painting Station"}
      - {module: painting_station, task: "paint the workpiece with the parameter {'color': 'blue', 'mode': 'stripe'}"}
      - {module: cnc_station, task: "process the workpiece with the parameter {'material': 'Metal', 'processing': 'Milling', 'spindle_rpm': 1200, 'cutting_depth': 1.0, 'cutting_length': 12}"}
      - {module: robot, task: "load the workpiece from CNC Station and transport it to user"}

# The command gateway (README "Safety"): which risk levels need a human. The lab runs its
# high-risk call (the CNC) unasked; a deployment or `shopfloor demo --approve high` asks.
gateway:
  policy: {low: auto, medium: auto, high: auto}
  approval_ttl_s: 120

# repeat_s: an event just like one that started a decision less than 5 plant seconds before
# starts none of its own (it is still in the prompt): a chattering sensor costs one decision
# per 5 s, not one per edge (the fault campaign: 9,355 decisions → 3,056, the same verdicts).
# decide_on: sop_events: only events the module's SOP answers or reacts to start a decision (a
# task's event does not: no step answers it); the others are still in the prompt. The default
# order with lab4: 76 decisions instead of 127-141, seeds 0-2 all success (every_event: 2 of 3,
# the robot drove off on its task before the station's request); the SOP program's 60 episodes
# of benchmarks/closed_loop.py give the same verdicts either way.
agents:
  storage_operator: &operator
    {role: operator, module: storage_station, model: operator, template: operator_compact.j2, repeat_s: 5, decide_on: sop_events}
  inspection_operator: {<<: *operator, module: inspection_station}
  cnc_operator: {<<: *operator, module: cnc_station}
  painting_operator: {<<: *operator, module: painting_station}
  robot_operator:
    <<: *operator
    module: robot
    subscription:
      include:
        - {scopes: [Robot], levels: [control, planning]}
        - {patterns: ["^BG42 detects"]}
  manager:
    role: manager
    model: manager
    subscription:
      include: [{levels: [planning]}, {scopes: [MES]}]
  summarizer:
    role: summarizer
    subscription:
      include: [{}]
