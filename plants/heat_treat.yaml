# A heat-treatment line in two cells, written for `shopfloor adapt` (issue #17): no model was
# trained on it, and nothing in it is named like the lab, the bottling line or the sorter.
# The hardening cell heats each steel shaft to the temperature its job names, quenches it and
# tests its hardness; soft shafts go down the scrap chute. The marking cell lasers the job's
# batch code onto each good shaft and racks it. Belts run all the time; stops hold the shafts at the machines.
plant:
  name: heat_treat
  description: >-
    A heat-treatment line: the hardening cell heats, quenches and tests each shaft and scraps
    the soft ones; the marking cell marks the good ones with their batch code and racks them.
  clock_start: "14:00:00"
  prompts: ../prompts
  manager_scope: Shop Control

models:
  default: local/gemma3-270m+heat_treat-adapted

objects:
  shaft: {id_prefix: shaft}

fragments:
  # What both cells have: job handling, the foreman, the halt, idling.
  cell_common:
    description: Job events, the foreman, halt and idle shared by both cells.
    placement: after
    functions:
      - name: page_foreman
        description: Page the foreman about a problem that needs a person.
        params:
          - {name: reason, type: string, free_text: true, description: "What is wrong, in a few words."}
        examples: ["page_foreman('quench tank failure')"]
        effect: {type: alert}
      - name: trip_cell
        description: Trip the cell's safety relay and stop every drive at once.
        effect: {type: emergency_stop}
      - name: idle
        description: Nothing to do now (a shaft is still on its way, a machine is still working).
        effect: {type: no_action}
    events:
      - {id: job_shop, trigger: {kind: task_assigned}, source: Manager, level: planning, scopes: [Shop Control],
         text: "Work order for {{ module }}: {{ task }}."}
      - {id: job_in, trigger: {kind: task_assigned}, source: Manager, level: planning, text: "Work order received: {{ task }}."}
      - {id: call_shop, trigger: {kind: call}, source: Operator, text: "{{ module }} sends {{ call }}."}
      - {id: foreman_paged, trigger: {kind: outcome, function: page_foreman, outcome: sent}, source: Operator,
         text: "The foreman is paged: {{ data.reason }}."}
      - {id: cell_tripped, trigger: {kind: outcome, function: trip_cell, outcome: stopped}, source: Operator,
         text: "{{ module }} is tripped."}
      - {id: power_lost, trigger: {kind: fault, fault: electrical}, text: "The cell's main breaker has tripped."}
      - {id: no_progress, trigger: {kind: timeout, after: 120}, text: "Nothing has moved for two minutes."}
    expected_reactions:
      power_lost: "page_foreman('main breaker tripped')"
      no_progress: "page_foreman('work order not progressing')"

modules:
  hardening_cell:
    name: Hardening Cell
    role: >-
      responsible for hardening one steel shaft at a time at the temperature of its work order
      and for sending every shaft that fails the hardness test to the scrap chute
    capabilities: ["harden one shaft at <temperature> degrees"]
    use: [cell_common]
    origin: [0.0, 0.0]
    component_intro: "The hardening cell is built from these parts:"
    components:
      - {kind: conveyor, id: roller_track, start: [0.0, 0.0], end: [1.2, 0.0], speed: 0.1, feeds: marking_cell.mark_belt,
         description: "The roller track carries each shaft from the infeed to the furnace stop and past the scrap gate to the marking cell."}
      - {kind: conveyor, id: scrap_chute, start: [0.95, -0.05], end: [0.95, -0.5], speed: 0.2,
         description: "The scrap chute takes the shafts the scrap gate pushes off the roller track to the scrap bin."}
      - {kind: holder, id: furnace_stop, conveyor: roller_track, at: 0.55, release_time: 2.0,
         description: "The furnace stop holds the shaft inside the induction coil, the quench ring and the hardness tester."}
      - {kind: proximity_sensor, id: LS1, conveyor: roller_track, at: 0.15,
         description: "LS1 sees a shaft come in on the roller track."}
      - {kind: proximity_sensor, id: LS2, conveyor: roller_track, at: 0.55,
         description: "LS2 sees a shaft at the furnace stop."}
      - {kind: proximity_sensor, id: LS3, conveyor: scrap_chute, at: 0.3,
         description: "LS3 sees a shaft in the scrap chute."}
      - {kind: proximity_sensor, id: LS4, conveyor: roller_track, at: 1.15,
         description: "LS4 sees a shaft leaving for the marking cell."}
      - {kind: process_machine, id: induction_coil, process: heating, holder: furnace_stop, position: [0.55, 0.15], duration: 5.0,
         description: "The induction coil heats the shaft at the furnace stop to the temperature asked for."}
      - {kind: process_machine, id: quench_ring, process: quenching, holder: furnace_stop, position: [0.55, -0.15], duration: 3.0,
         description: "The quench ring sprays the hot shaft with quench water."}
      - {kind: process_machine, id: hardness_tester, process: hardness_test, holder: furnace_stop, position: [0.6, 0.15],
         description: "The hardness tester presses a diamond tip into the quenched shaft and judges its hardness."}
      - {kind: switch, id: scrap_gate, conveyor: roller_track, at: 0.95, divert_to: scrap_chute,
         diverting: [scrap], passing: [keep],
         description: "The scrap gate pushes the next shaft into the scrap chute when set to scrap, or keeps it on the track."}
    functions:
      - name: release_furnace_stop
        description: Open the furnace stop for two seconds to let the tested shaft go on.
        effect: {type: holder_release, component: furnace_stop}
      - name: heat_shaft
        description: Heat the shaft at the furnace stop with the induction coil.
        params:
          - {name: temperature_c, type: int, min: 700, max: 1000, typical: [850], description: Target temperature in degrees Celsius.}
        examples: ["heat_shaft(850)"]
        effect: {type: machine_run, component: induction_coil}
        stamps: [{result: heated, params: [temperature_c]}]
      - name: quench_shaft
        description: Quench the hot shaft at the furnace stop.
        effect: {type: machine_run, component: quench_ring}
        stamps: [{result: quenched}]
      - name: test_hardness
        description: Let the hardness tester test the quenched shaft.
        effect: {type: machine_check, component: hardness_tester}
      - name: set_scrap_gate
        description: Set the scrap gate for the next shaft.
        params:
          - {name: action, type: string, enum: [scrap, keep], description: '"scrap" sends the shaft to the scrap chute, "keep" lets it go on to marking.'}
        examples: ["set_scrap_gate('keep')", "set_scrap_gate('scrap')"]
        effect: {type: switch_set, component: scrap_gate}
    events:
      - {id: shaft_waiting, trigger: {kind: rising, component: LS1}, text: "LS1 sees a {{ object }} coming in on the roller track."}
      - {id: shaft_at_furnace, trigger: {kind: rising, component: LS2}, text: "LS2 sees a {{ object }} at the furnace stop."}
      - {id: shaft_scrapped, trigger: {kind: rising, component: LS3}, text: "LS3 sees a {{ object }} in the scrap chute."}
      - {id: shaft_out, trigger: {kind: rising, component: LS4}, text: "LS4 sees a {{ object }} leaving for marking."}
      - {id: furnace_stop_open, trigger: {kind: outcome, component: furnace_stop, outcome: released}, text: "The furnace stop is open."}
      - {id: furnace_stop_stuck, trigger: {kind: outcome, component: furnace_stop, outcome: failed}, text: "The furnace stop does not open."}
      - {id: heating, trigger: {kind: outcome, function: heat_shaft, outcome: started}, text: "The coil heats the shaft to {{ data.temperature_c }} degrees."}
      - {id: heated, trigger: {kind: outcome, function: heat_shaft, outcome: finished}, text: "The shaft has reached {{ data.temperature_c }} degrees."}
      - {id: heat_failed, trigger: {kind: outcome, function: heat_shaft, outcome: failed}, text: "The induction coil stopped before the shaft was hot."}
      - {id: quenching, trigger: {kind: outcome, function: quench_shaft, outcome: started}, text: "Quench water sprays onto the shaft."}
      - {id: quenched, trigger: {kind: outcome, function: quench_shaft, outcome: finished}, text: "The shaft is quenched."}
      - {id: quench_failed, trigger: {kind: outcome, function: quench_shaft, outcome: failed}, text: "The quench ring failed."}
      - {id: hard_enough, trigger: {kind: outcome, function: test_hardness, outcome: verified}, text: "The hardness test passes the shaft."}
      - {id: too_soft, trigger: {kind: outcome, function: test_hardness, outcome: not_verified}, text: "The hardness test finds the shaft too soft."}
      - {id: gate_set, trigger: {kind: outcome, function: set_scrap_gate, outcome: set}, text: "The scrap gate is set to {{ data.action }}."}
      - {id: gate_stuck, trigger: {kind: outcome, function: set_scrap_gate, outcome: failed}, text: "The scrap gate does not move."}
    expected_reactions:
      furnace_stop_stuck: "page_foreman('furnace stop stuck')"
      heat_failed: "page_foreman('induction coil failure')"
      quench_failed: "page_foreman('quench ring failure')"
      gate_stuck: "page_foreman('scrap gate stuck')"
    sop:
      - name: hardening
        title: One shaft through heating, quenching and the hardness test
        done: [shaft_out, shaft_scrapped]
        steps:
          - {when: shaft_at_furnace, do: "heat_shaft({{ task.temperature }})", text: "When LS2 sees the shaft at the furnace stop, heat it to the temperature of the work order."}
          - {when: heated, do: "quench_shaft()", text: "When the shaft has reached its temperature, quench it."}
          - {when: quenched, do: "test_hardness()", text: "When the shaft is quenched, test its hardness."}
          - {when: hard_enough, do: "set_scrap_gate('keep')", text: "When the hardness test passes the shaft, set the scrap gate to keep."}
          - {when: too_soft, do: "set_scrap_gate('scrap')", text: "When the hardness test finds the shaft too soft, set the scrap gate to scrap."}
          - {when: gate_set, do: "release_furnace_stop()", text: "When the scrap gate is set, open the furnace stop."}

  marking_cell:
    name: Marking Cell
    role: responsible for lasering the batch code of its work order onto every good shaft and setting the shaft into a free slot of the rack
    capabilities: ["mark the shaft with batch code '<code>' and rack it"]
    use: [cell_common]
    origin: [1.25, 0.0]
    # Its order runs beside the hardening cell's: it ends with the shaft in the rack, or with the
    # shaft in the scrap chute (nothing to mark).
    task_start: with_previous
    component_intro: "The marking cell is built from these parts:"
    components:
      - {kind: conveyor, id: mark_belt, start: [0.0, 0.0], end: [0.5, 0.0], speed: 0.1,
         description: "The mark belt takes shafts from the hardening cell to the marking stop."}
      - {kind: holder, id: mark_stop, conveyor: mark_belt, at: 0.35, release_time: 2.0,
         description: "The marking stop holds the shaft under the laser and at the arm's pick point."}
      - {kind: proximity_sensor, id: LS5, conveyor: mark_belt, at: 0.35,
         description: "LS5 sees a shaft at the marking stop."}
      - {kind: process_machine, id: laser, process: marking, holder: mark_stop, position: [0.35, -0.15], duration: 3.0,
         description: "The laser engraves a text onto the shaft at the marking stop."}
      - {kind: shelf_storage, id: rack, origin: [0.2, 0.35], rows: [R], columns: [1, 2, 3, 4, 5], pitch: 0.08,
         description: "The rack has five slots, R_1 to R_5."}
      - {kind: robot_arm, id: loader, base: [0.35, 0.18], storage: rack,
         positions: {mark_stop: {holder: mark_stop}},
         pick_time: 2.0, place_time: 1.5, reset_time: 2.0,
         description: "The loader arm picks the marked shaft at the marking stop and sets it into a rack slot."}
    functions:
      - name: engrave
        description: Laser-engrave a text onto the shaft at the marking stop.
        params:
          - {name: text, type: string, description: "The text to engrave, the batch code of the work order."}
        examples: ["engrave('B-0000')"]
        effect: {type: machine_run, component: laser}
        stamps: [{result: marked, params: [text]}]
      - name: find_empty_slot
        description: Find an empty slot in the rack.
        effect: {type: query_free_shelf, component: rack}
      - name: grip_shaft
        description: Let the arm grip the shaft at a position.
        params:
          - &position {name: position, type: string, enum: [mark_stop, R_1, R_2, R_3, R_4, R_5],
                       description: "'mark_stop' or a rack slot such as 'R_1'."}
        examples: ["grip_shaft('mark_stop')"]
        effect: {type: arm_pick, component: loader}
      - name: set_shaft
        description: Let the arm set the shaft it holds into a position.
        params: [*position]
        examples: ["set_shaft('R_1')"]
        effect: {type: arm_place, component: loader}
      - name: park_arm
        description: Move the arm back to its park pose.
        effect: {type: arm_reset, component: loader}
    events:
      - {id: shaft_at_mark, trigger: {kind: rising, component: LS5}, text: "LS5 sees a {{ object }} at the marking stop."}
      - {id: engraving, trigger: {kind: outcome, function: engrave, outcome: started}, text: "The laser engraves '{{ data.text }}'."}
      - {id: engraved, trigger: {kind: outcome, function: engrave, outcome: finished}, text: "The shaft is engraved with '{{ data.text }}'."}
      - {id: engrave_failed, trigger: {kind: outcome, function: engrave, outcome: failed}, text: "The laser stopped before the text was done."}
      - {id: slot_empty, trigger: {kind: outcome, function: find_empty_slot, outcome: found}, text: "Rack slot {{ data.position }} is empty."}
      - {id: rack_full, trigger: {kind: outcome, function: find_empty_slot, outcome: none}, text: "The rack is full."}
      - {id: gripping, trigger: {kind: outcome, function: grip_shaft, outcome: started}, text: "The arm moves to grip the shaft at {{ data.position }}."}
      - {id: shaft_gripped, trigger: {kind: outcome, function: grip_shaft, outcome: finished}, text: "The arm holds the shaft from {{ data.position }}."}
      - {id: grip_failed, trigger: {kind: outcome, function: grip_shaft, outcome: failed}, text: "The arm could not grip at {{ data.position }}."}
      - {id: shaft_set, trigger: {kind: outcome, function: set_shaft, outcome: finished}, text: "The shaft sits in rack slot {{ data.position }}."}
      - {id: set_failed, trigger: {kind: outcome, function: set_shaft, outcome: failed}, text: "The arm could not set the shaft at {{ data.position }}."}
      - {id: arm_parked, trigger: {kind: outcome, function: park_arm, outcome: finished}, text: "The arm is parked."}
    interlocks:
      - {id: arm_moving, text: the loader arm is moving,
         blocks: [grip_shaft, set_shaft, park_arm], on_calls: [grip_shaft, set_shaft, park_arm],
         until: [shaft_gripped, grip_failed, shaft_set, set_failed, arm_parked], timeout_s: 30}
    expected_reactions:
      engrave_failed: "page_foreman('laser failure')"
      rack_full: "page_foreman('rack full')"
      grip_failed: "page_foreman('arm grip error')"
      set_failed: "page_foreman('arm set error')"
    sop:
      - name: marking
        title: One good shaft engraved and into the rack
        done: [arm_parked, hardening_cell.shaft_scrapped]
        steps:
          - {when: shaft_at_mark, do: "engrave('{{ task.code }}')", text: "When LS5 sees a shaft at the marking stop, engrave the batch code of the work order onto it."}
          - {when: engraved, do: "find_empty_slot()", text: "When the shaft is engraved, find an empty rack slot."}
          - {when: slot_empty, do: "grip_shaft('mark_stop')", text: "When an empty slot is known, let the arm grip the shaft at the marking stop."}
          - {when: shaft_gripped, do: "set_shaft('{{ memory.slot_empty.position }}')", text: "When the arm holds the shaft, set it into the empty slot."}
          - {when: shaft_set, do: "park_arm()", text: "When the shaft sits in the rack, park the arm."}

# A hardening task names its temperature ("... at 850 degrees"), a marking task its batch code
# in quotes ("... batch code 'B-2024' ...").
task_patterns:
  - "at (?P<temperature>\\d+) degrees"
  - "batch code '(?P<code>[^']+)'"

planning_examples:
  - order: "harden two shafts at 850 degrees and mark the good ones with batch code 'B-3107'"
    tasks:
      - {module: hardening_cell, task: "harden one shaft at 850 degrees"}
      - {module: marking_cell, task: "mark the shaft with batch code 'B-3107' and rack it"}
      - {module: hardening_cell, task: "harden one shaft at 850 degrees"}
      - {module: marking_cell, task: "mark the shaft with batch code 'B-3107' and rack it"}
  - order: "harden a shaft at 820 degrees and mark it with batch code 'K-0412'"
    tasks:
      - {module: hardening_cell, task: "harden one shaft at 820 degrees"}
      - {module: marking_cell, task: "mark the shaft with batch code 'K-0412' and rack it"}

# As in the lab: only events the module's SOP answers or reacts to start a decision (the others
# are still in the prompt), and an event just like one that started a decision less than 5 plant
# seconds before starts none (a chattering LS4, the hardening cell's outlet, had started 119
# decisions, every one idle(), in 79 plant seconds).
agents:
  hardening_operator:
    role: operator
    module: hardening_cell
    model: default
    decide_on: sop_events
    repeat_s: 5
  marking_operator:
    role: operator
    module: marking_cell
    model: default
    decide_on: sop_events
    repeat_s: 5
  shop_manager:
    role: manager
    subscription:
      include: [{levels: [planning]}]
  reporter:
    role: summarizer
    subscription:
      include: [{}]
