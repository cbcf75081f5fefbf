# A one-station parcel sorting line: proves the schema is general. Nothing here is
# named like the reference plant.
plant:
  name: sorter
  description: A single sorting cell that reads each parcel's tag and sends rejects to a bin.
  clock_start: "08:00:00"
  prompts: ../prompts
  manager_scope: Dispatch

models:
  default: local/gemma3-270m+sorter-adapted3

modules:
  sorting_cell:
    name: Sorting Cell
    role: responsible for reading the tag of each arriving parcel and routing it to the accepted outlet or to the reject bin
    capabilities: ["sort one parcel, sending it to the reject bin if its tag says '<reject criterion>'"]
    component_intro: "There are three belts in this sorting cell. They carry the parcels:"
    components:
      - {kind: conveyor, id: infeed_belt, start: [0.0, 0.0], end: [1.0, 0.0], speed: 0.2, feeds: accept_belt,
         description: "The infeed belt brings parcels from the loading dock past the tag gate to the diverter."}
      - {kind: conveyor, id: accept_belt, start: [1.05, 0.0], end: [2.0, 0.0], speed: 0.2,
         description: "The accept belt carries accepted parcels to the shipping outlet."}
      - {kind: conveyor, id: reject_chute, start: [0.8, -0.05], end: [0.8, -0.6], speed: 0.3,
         description: "The reject chute drops rejected parcels into the reject bin."}
      - {kind: proximity_sensor, id: PE1, conveyor: infeed_belt, at: 0.05, range: 0.03,
         description: "PE1 is a photo eye at the start of the infeed belt; it sees a parcel arrive."}
      - {kind: proximity_sensor, id: PE2, conveyor: accept_belt, at: 0.9, range: 0.03,
         description: "PE2 is a photo eye at the end of the accept belt; it sees a parcel leave."}
      - {kind: holder, id: gate, conveyor: infeed_belt, at: 0.5, release_time: 2.0,
         description: "The gate stops each parcel at the tag reader until it is opened."}
      - {kind: proximity_sensor, id: PE4, conveyor: reject_chute, at: 0.1, range: 0.03,
         description: "PE4 is a photo eye on the reject chute; it sees a rejected parcel go to the bin."}
      - {kind: proximity_sensor, id: PE3, conveyor: infeed_belt, at: 0.5, range: 0.03,
         description: "PE3 is a photo eye at the gate; it sees a parcel waiting there."}
      - {kind: rfid_reader, id: tag_reader, conveyor: infeed_belt, at: 0.5,
         description: "The tag reader reads the RFID tag of the parcel waiting at the gate."}
      - {kind: switch, id: diverter, conveyor: infeed_belt, at: 0.8, divert_to: reject_chute, diverting: [divert], passing: [continue],
         description: "The diverter pushes parcels from the infeed belt into the reject chute when set to reject."}
    functions:
      - name: run_belts
        description: Run the infeed and accept belts for some seconds.
        params:
          - {name: direction, type: string, enum: [forward, reverse]}
          - {name: time, type: float, min: 0.5, max: 30, typical: [3, 6]}
        examples: ["run_belts('forward', 6)"]
        effect: {type: conveyor_run, component: infeed_belt}
      - name: open_gate
        description: Open the gate for two seconds to let the waiting parcel go.
        effect: {type: holder_release, component: gate}
      - name: read_tag
        description: Read the RFID tag of the parcel at the gate.
        effect: {type: rfid_read, component: tag_reader}
      - name: set_diverter
        description: Set the diverter for the next parcel.
        params:
          - {name: action, type: string, enum: [divert, continue], description: '"divert" sends the parcel to the reject chute.'}
        examples: ["set_diverter('divert')", "set_diverter('continue')"]
        effect: {type: switch_set, component: diverter}
      - name: call_operator
        description: Ask a human operator for help.
        params:
          - {name: reason, type: string, free_text: true, description: What is wrong.}
        examples: ["call_operator('tag unreadable')"]
        effect: {type: alert}
      - name: wait
        description: Nothing to do now.
        effect: {type: no_action}
    events:
      - {id: task, trigger: {kind: task_assigned}, source: Manager, level: planning, text: "order: {{ task }}."}
      - {id: task_dispatch, trigger: {kind: task_assigned}, source: Manager, level: planning, scopes: [Dispatch], text: "Order for {{ module }}: {{ task }}."}
      - {id: call, trigger: {kind: call}, source: Operator, text: "{{ module }} calls function: {{ call }}."}
      - {id: parcel_arrived, trigger: {kind: rising, component: PE1}, text: "PE1 sees a parcel at the infeed."}
      - {id: parcel_at_gate, trigger: {kind: rising, component: PE3}, text: "PE3 sees a parcel at the gate."}
      - {id: parcel_left_gate, trigger: {kind: falling, component: PE3}, text: "The parcel has left the gate."}
      - {id: parcel_shipped, trigger: {kind: rising, component: PE2}, text: "PE2 sees a parcel at the shipping outlet."}
      - {id: parcel_rejected, trigger: {kind: rising, component: PE4}, text: "PE4 sees a parcel on the reject chute."}
      - {id: belts_started, trigger: {kind: outcome, component: infeed_belt, outcome: started}, source: Operator, text: "The belts run for {{ data.time }} seconds."}
      - {id: belts_failed, trigger: {kind: outcome, component: infeed_belt, outcome: failed}, text: "The belts do not move."}
      - {id: gate_opened, trigger: {kind: outcome, component: gate, outcome: released}, text: "The gate is open."}
      - {id: gate_stuck, trigger: {kind: outcome, component: gate, outcome: failed}, text: "The gate does not open."}
      - {id: tag_read, trigger: {kind: outcome, component: tag_reader, outcome: read}, text: "Tag of the parcel: {{ data.info }}"}
      - {id: tag_failed, trigger: {kind: outcome, component: tag_reader, outcome: failed}, text: "The tag cannot be read."}
      - {id: diverter_set, trigger: {kind: outcome, component: diverter, outcome: set}, text: "The diverter is set to {{ data.action }}."}
      - {id: operator_called, trigger: {kind: outcome, function: call_operator, outcome: sent}, source: Operator, text: "An operator is called: {{ data.reason }}."}
    sop:
      - name: sorting
        done: [parcel_shipped, parcel_rejected]
        steps:
          - {when: parcel_arrived, do: "run_belts('forward', 6)", text: "When PE1 sees a parcel at the infeed, run the belts forward for 6 seconds."}
          - {when: parcel_at_gate, do: "read_tag()", text: "When PE3 sees a parcel at the gate, read its tag."}
          - {when: tag_read, do: "set_diverter('{{ 'divert' if task.criterion and task.criterion in data.info else 'continue' }}')",
             text: "When the tag is read, set the diverter to divert if the tag matches the order's reject criterion, otherwise to continue.",
             # The reason states the two texts side by side before it decides: a small model
             # compares what it has just written far better than two lines of the log apart.
             reason: "Reject criterion '{{ task.criterion }}'; the tag reads '{{ data.info }}': {{ 'a match, so divert' if task.criterion and task.criterion in data.info else 'no match, so continue' }}."}
          - {when: diverter_set, do: "open_gate()", text: "When the diverter is set, open the gate."}
          - {when: parcel_left_gate, do: "run_belts('forward', 6)", text: "When the parcel has left the gate, run the belts forward for 6 seconds."}
    expected_reactions:
      gate_stuck: "call_operator('gate failure')"
      tag_failed: "call_operator('tag unreadable')"
      belts_failed: "call_operator('belt failure')"

# The order's reject criterion is the quoted text of the task ("... whose tag says 'damaged'").
task_patterns:
  - "'(?P<criterion>[^']+)'"

planning_examples:
  - order: "sort the incoming parcels, rejecting those whose tag says 'damaged'"
    tasks:
      - {module: sorting_cell, task: "sort one parcel, sending it to the reject bin if its tag says 'damaged'"}
      - {module: sorting_cell, task: "sort one parcel, sending it to the reject bin if its tag says 'damaged'"}
      - {module: sorting_cell, task: "sort one parcel, sending it to the reject bin if its tag says 'damaged'"}

agents:
  sorter_operator:
    role: operator
    module: sorting_cell
    model: default
    # Only events the SOP answers start a decision, not the order's: deciding on it, the adapter
    # set the diverter and opened the gate with no parcel there (closed loop 1 of 3 -> 3 of 3).
    decide_on: sop_events
    # Each parcel is a task: the prompt starts at the newest one, so the previous parcel's
    # set_diverter('divert') does not pull this one's choice (held-out sorter, generalist12:
    # 87.2% with the whole history, 94.9% from the task on; sorter-adapted3 100% either way).
    history_from: task
  dispatcher:
    role: manager
    subscription:
      include: [{levels: [planning]}]
  reporter:
    role: summarizer
    subscription:
      include: [{}]
