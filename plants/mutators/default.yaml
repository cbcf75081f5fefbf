# The default plant mutator (`shopfloor plant mutate PLANT --mutator plants/mutators/default.yaml`).
#
# Each section is one kind of edit (its KIND is the section name: rename, retime, params,
# reorder, paraphrase, module); `p` is the chance a variant gets that edit at all, `share`
# the share of the candidates it touches. Callers hold out kinds with `--exclude` (e.g. the
# lab's retime and reorder edits are a measured held-out group, never trained on).
# Word tables map a word or phrase of the source plant to alternatives; a variant draws one.
name: default
description: Renames, run times, switch values, alert texts, step order, paraphrases, dropped modules.

rename:
  p: 0.9
  share: 0.8
  # Component ids by kind: {n} a number, {a} a letter; one pattern per kind and variant,
  # numbered in a shuffled order (so a number says nothing about the position).
  components:
    proximity_sensor: ["PX{n}", "B{n}", "prox_{n}", "S{n}0", "IS{n}"]
    rfid_reader: ["RF{n}", "tag_reader_{n}", "ID{n}"]
    conveyor: ["belt_{a}", "CV{n}", "K{n}", "band_{n}"]
    holder: ["stop_{n}", "HD{n}", "clamp_{a}"]
    switch: ["W{n}", "diverter_{n}", "gate_{a}"]
  number_offsets: [0, 0, 10, 20, 100]
  # Function names: whole names first, then patterns (regex -> templates, \1 its groups), then
  # the name's words one by one.
  function_names:
    alert_to_supervisor: [notify_shift_lead, call_operator, raise_alarm, report_problem]
    no_action: [stand_by, wait, idle, nothing_to_do]
    emergency_stop: [halt_all, stop_everything, e_stop]
    switch_actuate: [set_switch, switch_set, actuate_diverter]
    transport_robot_request: [request_transport, call_robot, order_pickup]
    call_operator: [notify_shift_lead, alert_to_supervisor, raise_alarm]
    wait: [no_action, stand_by, idle]
    notify_shift_lead: [alert_to_supervisor, call_operator, raise_alarm]
    stand_by: [no_action, wait, idle]
  function_patterns:
    - {match: '^conveyor_(\d+)_run$', to: ['run_belt_\1', 'belt_\1_start', 'drive_conveyor_\1', 'move_line_\1']}
    - {match: '^release_holder_(\w+)$', to: ['open_holder_\1', 'free_\1', 'release_\1']}
  function_words:
    conveyor: [belt, band, line]
    run: [drive, start, move]
    release: [open, free, lower]
    holder: [stop, clamp, hold]
    robot: [manipulator, gripper]
    arm: [arm, picker]
    pick: [grab, take]
    place: [put, set]
    reset: [home, park]
    query: [find, lookup]
    check: [verify, test]
    verify: [check, confirm]
    workpiece: [part, item]
    load: [fetch, take_in]
    unload: [drop_off, hand_over]
    navigate: [drive, travel]
    open: [release, lift]
    gate: [barrier, flap]
    read: [scan, read]
    tag: [label, code]
    set: [switch, put]
    fill: [dose, fill]
    bottle: [container, bottle]
    find: [locate, search]
    free: [empty, open]
  # Module display names word by word ("Storage Station" -> "Warehouse Cell").
  module_words:
    Station: [Cell, Unit, Workstation, Station]
    Cell: [Station, Unit, Area]
    Storage: [Warehouse, Stock, Depot]
    Inspection: [Quality, Check, Testing]
    CNC: [Milling, Machining, Lathe]
    Painting: [Coating, Paint, Finishing]
    Sorting: [Routing, Diverting]
    Bottling: [Filling, Beverage]
    Palletizing: [Stacking, Loading]

retime:
  p: 0.7
  share: 0.5
  # Factors by parameter name ("*": any other numeric parameter); results are rounded to
  # `decimals` and kept within the parameter's min/max. Shorter run times can starve a
  # belt: `--check` rejects variants whose episode then does not complete.
  factors:
    time: [1.25, 1.5, 2.0]
    "*": [0.8, 1.25, 1.5]
  decimals: 0

params:
  p: 0.5
  # Values of a switch's setting (its `diverting` / `passing` lists follow).
  enum_values:
    divert: [push, reject, branch]
    continue: [pass, straight, keep]
    reject: [divert, eject]
    pass: [continue, accept]
  # Phrases of the expected alert texts.
  alert_phrases:
    does not move: [is stuck, fails to move, does not run]
    does not release: [is stuck closed, does not open]
    does not divert: [is stuck]
    not verified: [rejected, not accepted]
    failure: [fault, error, breakdown]
    not ready: [unavailable, not available]
    stuck: [blocked, jammed]
    error: [fault, failure]

reorder:
  p: 0.5
  swaps: 1

paraphrase:
  p: 0.8
  share: 0.5
  sop:
    "When ": ["Once ", "As soon as ", "After ", "If "]
    transport it on: [move it on, carry it on, run it on]
    transport the workpiece on: [move the workpiece on, carry the workpiece on]
    release the holder: [open the holder, lower the holder]
    detects the workpiece: [sees the workpiece, reports the workpiece]
    is verified for further processing: [passes the check, is accepted for processing]
    check the status of: [query the status of, verify the state of]
    starts running: [begins to run, is running]
    load the workpiece: [take the workpiece, pick up the workpiece]
    unload the workpiece: [put the workpiece down, hand over the workpiece]
    navigate to: [drive to, travel to, go to]
    let the arm pick: [have the arm pick, make the arm pick]
    set it onto: [put it onto, place it onto]
    open the: [lower the, release the]
  events:
    " detects a ": [" sees a ", " reports a ", " registers a "]
    " passes ": [" has passed ", " leaves "]
    " starts running for ": [" runs for ", " is running for "]
    " fails to move ": [" cannot move ", " does not move "]
    " is released.": [" is open.", " has released."]
    " is raised.": [" is closed again.", " holds again."]
    " fails to be released.": [" does not open.", " is stuck."]
    " sees a ": [" detects a ", " reports a "]
    " is open.": [" has opened.", " is released."]
    " does not open.": [" is stuck.", " fails to open."]
    "Robot arm has successfully completed": ["The robot arm has completed", "The arm has finished"]

module:
  p_drop: 0.15
