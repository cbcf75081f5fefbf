# A bottling line in two cells: a bottling cell (infeed, filler, capper, a vision check and a
# reject gate) and a palletizing cell (an arm that sets good bottles onto pallet places).
# Written only in YAML: it uses the generic component kinds and effects, with names of its own.
# Belts run all the time (no function drives them); stops hold each bottle at a station.
plant:
  name: bottling
  description: >-
    A bottling line: the bottling cell fills, caps and checks each bottle and sends bad ones
    through the reject gate; the palletizing cell sets the good ones onto a pallet.
  clock_start: "06:00:00"
  prompts: ../prompts
  manager_scope: Line Control

models:
  default: local/gemma3-270m+bottling-adapted3

objects:
  bottle: {id_prefix: bottle}

fragments:
  # What both cells have: job handling, the call line, the shift lead, the halt, standing by.
  cell_common:
    description: Job events, the shift lead, halt and stand-by shared by both cells.
    placement: after
    functions:
      - name: notify_shift_lead
        description: Tell the shift lead about a problem that needs a person.
        params:
          - {name: reason, type: string, free_text: true, description: "What is wrong, in a few words."}
        examples: ["notify_shift_lead('reject gate stuck')"]
        effect: {type: alert}
      - name: halt_cell
        description: Halt everything the cell is doing at once.
        effect: {type: emergency_stop}
      - name: stand_by
        description: Nothing to do now (a bottle is still on its way, a machine is still working).
        effect: {type: no_action}
    events:
      - {id: job_in_line, trigger: {kind: task_assigned}, source: Manager, level: planning, scopes: [Line Control],
         text: "Job for {{ module }}: {{ task }}."}
      - {id: job_in, trigger: {kind: task_assigned}, source: Manager, level: planning, text: "New job: {{ task }}."}
      - {id: call_line, trigger: {kind: call}, source: Operator, text: "{{ module }} issues {{ call }}."}
      - {id: lead_notified, trigger: {kind: outcome, function: notify_shift_lead, outcome: sent}, source: Operator,
         text: "The shift lead is notified: {{ data.reason }}."}
      - {id: cell_halted, trigger: {kind: outcome, function: halt_cell, outcome: stopped}, source: Operator,
         text: "{{ module }} is halted."}
      - {id: power_lost, trigger: {kind: fault, fault: electrical}, text: "The cell has lost power."}
      - {id: no_progress, trigger: {kind: timeout, after: 120}, text: "No progress for two minutes."}
    expected_reactions:
      power_lost: "notify_shift_lead('power lost')"
      no_progress: "notify_shift_lead('no progress on the job')"

modules:
  bottling_cell:
    name: Bottling Cell
    role: >-
      responsible for filling, capping and checking one bottle at a time and for sending every
      bottle that fails the vision check to the reject lane
    capabilities: ["fill, cap and check one bottle of '<product>'"]
    use: [cell_common]
    origin: [0.0, 0.0]
    component_intro: "The bottling cell has these parts:"
    components:
      - {kind: conveyor, id: infeed, start: [0.0, 0.0], end: [1.2, 0.0], speed: 0.1, feeds: palletizing_cell.pick_belt,
         description: "The infeed belt carries bottles past the entry stop, the filler, the capper and the reject gate to the palletizing cell."}
      - {kind: conveyor, id: reject_lane, start: [0.95, -0.05], end: [0.95, -0.5], speed: 0.2,
         description: "The reject lane takes the bottles the reject gate pushes off the infeed belt to the reject bin."}
      - {kind: holder, id: entry_stop, conveyor: infeed, at: 0.15, release_time: 2.0,
         description: "The entry stop holds each arriving bottle until the cell takes it."}
      - {kind: holder, id: fill_stop, conveyor: infeed, at: 0.45, release_time: 2.0,
         description: "The fill stop holds the bottle under the filler."}
      - {kind: holder, id: cap_stop, conveyor: infeed, at: 0.75, release_time: 2.0,
         description: "The cap stop holds the bottle under the capper and the vision camera."}
      - {kind: proximity_sensor, id: PX1, conveyor: infeed, at: 0.15,
         description: "PX1 sees a bottle waiting at the entry stop."}
      - {kind: proximity_sensor, id: PX2, conveyor: infeed, at: 0.45,
         description: "PX2 sees a bottle at the fill stop."}
      - {kind: proximity_sensor, id: PX3, conveyor: infeed, at: 0.75,
         description: "PX3 sees a bottle at the cap stop."}
      - {kind: proximity_sensor, id: PX4, conveyor: reject_lane, at: 0.3,
         description: "PX4 sees a bottle in the reject lane."}
      - {kind: proximity_sensor, id: PX5, conveyor: infeed, at: 1.15,
         description: "PX5 sees a bottle leaving for the palletizing cell."}
      - {kind: process_machine, id: filler, process: filling, holder: fill_stop, position: [0.45, 0.15], duration: 4.0,
         description: "The filler fills the bottle at the fill stop with the volume asked for."}
      - {kind: process_machine, id: capper, process: capping, holder: cap_stop, position: [0.75, 0.15], duration: 3.0,
         description: "The capper screws a cap onto the bottle at the cap stop."}
      - {kind: process_machine, id: camera, process: vision_check, holder: cap_stop, position: [0.75, -0.15],
         description: "The vision camera checks the capped bottle at the cap stop (fill level, cap, label)."}
      - {kind: switch, id: reject_gate, conveyor: infeed, at: 0.95, divert_to: reject_lane,
         diverting: [reject], passing: [pass],
         description: "The reject gate pushes the next bottle into the reject lane when set to reject, or lets it pass."}
    functions:
      - name: open_entry_stop
        description: Lower the entry stop for two seconds to let the waiting bottle in.
        effect: {type: holder_release, component: entry_stop}
      - name: open_fill_stop
        description: Lower the fill stop for two seconds to let the filled bottle go on.
        effect: {type: holder_release, component: fill_stop}
      - name: open_cap_stop
        description: Lower the cap stop for two seconds to let the checked bottle go on.
        effect: {type: holder_release, component: cap_stop}
      - name: fill_bottle
        description: Fill the bottle at the fill stop.
        params:
          - {name: volume_ml, type: int, min: 100, max: 1500, typical: [500], description: Volume to fill in millilitres.}
        examples: ["fill_bottle(500)"]
        effect: {type: machine_run, component: filler}
        stamps: [{result: filled, params: [volume_ml]}]
      - name: screw_cap
        description: Screw a cap onto the bottle at the cap stop.
        params:
          - {name: torque_ncm, type: int, min: 50, max: 300, typical: [120], description: Closing torque in newton centimetres.}
        examples: ["screw_cap(120)"]
        effect: {type: machine_run, component: capper}
        stamps: [{result: capped, params: [torque_ncm]}]
      - name: check_bottle
        description: Let the vision camera check the bottle at the cap stop.
        effect: {type: machine_check, component: camera}
      - name: set_reject_gate
        description: Set the reject gate for the next bottle.
        params:
          - {name: action, type: string, enum: [reject, pass], description: '"reject" sends the bottle to the reject lane, "pass" lets it go on to palletizing.'}
        examples: ["set_reject_gate('pass')", "set_reject_gate('reject')"]
        effect: {type: switch_set, component: reject_gate}
    events:
      - {id: bottle_waiting, trigger: {kind: rising, component: PX1}, text: "PX1 sees a {{ object }} at the entry stop."}
      - {id: bottle_at_filler, trigger: {kind: rising, component: PX2}, text: "PX2 sees a {{ object }} at the fill stop."}
      - {id: bottle_at_capper, trigger: {kind: rising, component: PX3}, text: "PX3 sees a {{ object }} at the cap stop."}
      - {id: bottle_rejected, trigger: {kind: rising, component: PX4}, text: "PX4 sees a {{ object }} in the reject lane."}
      - {id: bottle_out, trigger: {kind: rising, component: PX5}, text: "PX5 sees a {{ object }} leaving for palletizing."}
      - {id: entry_open, trigger: {kind: outcome, component: entry_stop, outcome: released}, text: "The entry stop is open."}
      - {id: entry_stuck, trigger: {kind: outcome, component: entry_stop, outcome: failed}, text: "The entry stop does not open."}
      - {id: fill_stop_open, trigger: {kind: outcome, component: fill_stop, outcome: released}, text: "The fill stop is open."}
      - {id: fill_stop_stuck, trigger: {kind: outcome, component: fill_stop, outcome: failed}, text: "The fill stop does not open."}
      - {id: cap_stop_open, trigger: {kind: outcome, component: cap_stop, outcome: released}, text: "The cap stop is open."}
      - {id: cap_stop_stuck, trigger: {kind: outcome, component: cap_stop, outcome: failed}, text: "The cap stop does not open."}
      - {id: filling, trigger: {kind: outcome, function: fill_bottle, outcome: started}, text: "Filling {{ data.volume_ml }} ml."}
      - {id: filled, trigger: {kind: outcome, function: fill_bottle, outcome: finished}, text: "The bottle is filled with {{ data.volume_ml }} ml."}
      - {id: fill_failed, trigger: {kind: outcome, function: fill_bottle, outcome: failed}, text: "The filler stopped before the bottle was full."}
      - {id: capping, trigger: {kind: outcome, function: screw_cap, outcome: started}, text: "The capper closes the bottle at {{ data.torque_ncm }} Ncm."}
      - {id: capped, trigger: {kind: outcome, function: screw_cap, outcome: finished}, text: "The bottle is capped."}
      - {id: cap_failed, trigger: {kind: outcome, function: screw_cap, outcome: failed}, text: "The capper failed."}
      - {id: check_passed, trigger: {kind: outcome, function: check_bottle, outcome: verified}, text: "The vision check passes the bottle."}
      - {id: check_failed, trigger: {kind: outcome, function: check_bottle, outcome: not_verified}, text: "The vision check fails the bottle."}
      - {id: gate_set, trigger: {kind: outcome, function: set_reject_gate, outcome: set}, text: "The reject gate is set to {{ data.action }}."}
      - {id: gate_stuck, trigger: {kind: outcome, function: set_reject_gate, outcome: failed}, text: "The reject gate does not move."}
    expected_reactions:
      entry_stuck: "notify_shift_lead('entry stop stuck')"
      fill_stop_stuck: "notify_shift_lead('fill stop stuck')"
      cap_stop_stuck: "notify_shift_lead('cap stop stuck')"
      fill_failed: "notify_shift_lead('filler failure')"
      cap_failed: "notify_shift_lead('capper failure')"
      gate_stuck: "notify_shift_lead('reject gate stuck')"
    sop:
      - name: bottling
        title: One bottle through filling, capping and the vision check
        done: [bottle_out, bottle_rejected]
        steps:
          - {when: job_in, do: "open_entry_stop()", text: "When a new job arrives, open the entry stop to take the waiting bottle in."}
          - {when: bottle_at_filler, do: "fill_bottle(500)", text: "When PX2 sees the bottle at the fill stop, fill it with 500 ml."}
          - {when: filled, do: "open_fill_stop()", text: "When the bottle is filled, open the fill stop."}
          - {when: bottle_at_capper, do: "screw_cap(120)", text: "When PX3 sees the bottle at the cap stop, screw its cap on at 120 Ncm."}
          - {when: capped, do: "check_bottle()", text: "When the bottle is capped, let the vision camera check it."}
          - {when: check_passed, do: "set_reject_gate('pass')", text: "When the vision check passes the bottle, set the reject gate to pass."}
          - {when: check_failed, do: "set_reject_gate('reject')", text: "When the vision check fails the bottle, set the reject gate to reject."}
          - {when: gate_set, do: "open_cap_stop()", text: "When the reject gate is set, open the cap stop."}

  palletizing_cell:
    name: Palletizing Cell
    role: responsible for setting every good bottle that reaches its pick point onto a free place of the pallet
    capabilities: ["palletize the bottle if it passes the check"]
    use: [cell_common]
    origin: [1.25, 0.0]
    # Its job runs beside the bottling cell's: it ends with the bottle on the pallet, or with the
    # bottle in the reject lane (nothing to palletize).
    task_start: with_previous
    component_intro: "The palletizing cell has these parts:"
    components:
      - {kind: conveyor, id: pick_belt, start: [0.0, 0.0], end: [0.5, 0.0], speed: 0.1,
         description: "The pick belt takes bottles from the bottling cell to the pick stop."}
      - {kind: holder, id: pick_stop, conveyor: pick_belt, at: 0.35, release_time: 2.0,
         description: "The pick stop holds the bottle at the arm's pick point."}
      - {kind: proximity_sensor, id: PX6, conveyor: pick_belt, at: 0.35,
         description: "PX6 sees a bottle at the pick point."}
      - {kind: shelf_storage, id: pallet, origin: [0.2, 0.35], rows: [P], columns: [1, 2, 3, 4], pitch: 0.08,
         description: "The pallet has four places, P_1 to P_4."}
      - {kind: robot_arm, id: palletizer, base: [0.35, 0.18], storage: pallet,
         positions: {pick_point: {holder: pick_stop}},
         pick_time: 2.0, place_time: 1.5, reset_time: 2.0,
         description: "The palletizing arm picks the bottle at the pick point and sets it onto a pallet place."}
    functions:
      - name: find_free_place
        description: Find a free place on the pallet.
        effect: {type: query_free_shelf, component: pallet}
      - name: pick_bottle
        description: Let the arm pick the bottle at a position.
        params:
          - &position {name: position, type: string, enum: [pick_point, P_1, P_2, P_3, P_4],
                       description: "'pick_point' or a pallet place such as 'P_1'."}
        examples: ["pick_bottle('pick_point')"]
        effect: {type: arm_pick, component: palletizer}
      - name: place_bottle
        description: Let the arm set the bottle it holds onto a position.
        params: [*position]
        examples: ["place_bottle('P_1')"]
        effect: {type: arm_place, component: palletizer}
      - name: home_arm
        description: Move the arm back to its home pose.
        effect: {type: arm_reset, component: palletizer}
    events:
      - {id: bottle_at_pick, trigger: {kind: rising, component: PX6}, text: "PX6 sees a {{ object }} at the pick point."}
      - {id: place_free, trigger: {kind: outcome, function: find_free_place, outcome: found}, text: "Pallet place {{ data.position }} is free."}
      - {id: pallet_full, trigger: {kind: outcome, function: find_free_place, outcome: none}, text: "The pallet is full."}
      - {id: picking, trigger: {kind: outcome, function: pick_bottle, outcome: started}, text: "The arm reaches for the bottle at {{ data.position }}."}
      - {id: bottle_picked, trigger: {kind: outcome, function: pick_bottle, outcome: finished}, text: "The arm holds the bottle from {{ data.position }}."}
      - {id: pick_failed, trigger: {kind: outcome, function: pick_bottle, outcome: failed}, text: "The arm could not pick at {{ data.position }}."}
      - {id: bottle_placed, trigger: {kind: outcome, function: place_bottle, outcome: finished}, text: "The bottle stands on pallet place {{ data.position }}."}
      - {id: place_failed, trigger: {kind: outcome, function: place_bottle, outcome: failed}, text: "The arm could not place at {{ data.position }}."}
      - {id: arm_home, trigger: {kind: outcome, function: home_arm, outcome: finished}, text: "The arm is home."}
    interlocks:
      - {id: arm_moving, text: the palletizing arm is moving,
         blocks: [pick_bottle, place_bottle, home_arm], on_calls: [pick_bottle, place_bottle, home_arm],
         until: [bottle_picked, pick_failed, bottle_placed, place_failed, arm_home], timeout_s: 30}
    expected_reactions:
      pallet_full: "notify_shift_lead('pallet full')"
      pick_failed: "notify_shift_lead('arm pick error')"
      place_failed: "notify_shift_lead('arm place error')"
    sop:
      - name: palletizing
        title: One good bottle onto the pallet
        done: [arm_home, bottling_cell.bottle_rejected]
        steps:
          - {when: bottle_at_pick, do: "find_free_place()", text: "When PX6 sees a bottle at the pick point, find a free pallet place."}
          - {when: place_free, do: "pick_bottle('pick_point')", text: "When a free place is known, let the arm pick the bottle at the pick point."}
          - {when: bottle_picked, do: "place_bottle('{{ memory.place_free.position }}')", text: "When the arm holds the bottle, set it onto the free place."}
          - {when: bottle_placed, do: "home_arm()", text: "When the bottle stands on the pallet, move the arm home."}

planning_examples:
  - order: "bottle two units of apple juice and palletize those that pass the check"
    tasks:
      - {module: bottling_cell, task: "fill, cap and check one bottle of 'apple juice'"}
      - {module: palletizing_cell, task: "palletize the bottle if it passes the check"}
      - {module: bottling_cell, task: "fill, cap and check one bottle of 'apple juice'"}
      - {module: palletizing_cell, task: "palletize the bottle if it passes the check"}

# Who besides the operators may command the line through the gateway: the OPC UA server
# (`shopfloor up plants/bottling.yaml -s twin -s observer -s opcua`: an HMI's calls).
gateway:
  identities:
    opcua: {modules: ["*"], description: "the OPC UA server (an HMI or SCADA client's method calls)"}

agents:
  bottling_operator:
    role: operator
    module: bottling_cell
    model: default
  palletizing_operator:
    role: operator
    module: palletizing_cell
    model: default
  line_manager:
    role: manager
    subscription:
      include: [{levels: [planning]}]
  reporter:
    role: summarizer
    subscription:
      include: [{}]
