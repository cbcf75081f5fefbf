# Plant variant gen_cell_3_v3 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_cell_3_v3
  description: A generated plant of family 'cell' (seed 3) that handles castings.
  clock_start: '22:00:00'
  prompts: ../../../../prompts
  manager_scope: Plant Control
models:
  default: local/gemma3-270m
objects:
  casting:
    id_prefix: casting
    shape: cube
modules:
  finishing_unit:
    name: Finishing Unit
    role: responsible for taking one casting at a time through its stations to the pick cell
    capabilities:
    - process one casting of '<product>'
    origin:
    - 0.0
    - 0.0
    component_intro: 'The Finishing Unit has these parts:'
    components:
    - kind: conveyor
      id: main_track
      start:
      - 0.0
      - 0.0
      end:
      - 0.75
      - 0.0
      speed: 0.15
      description: The main belt main_track runs all the time and carries the castings past the stops.
      feeds: pick_unit.pick_track
    - kind: holder
      id: queue_hold
      conveyor: main_track
      at: 0.15
      release_time: 2.0
      description: The queue stop queue_hold holds each casting until it is opened.
    - kind: proximity_sensor
      id: PS11
      conveyor: main_track
      at: 0.15
      description: PS11 sees a casting at the queue stop.
    - kind: holder
      id: quench_hold
      conveyor: main_track
      at: 0.45
      release_time: 2.5
      description: The quench stop quench_hold holds each casting until it is opened.
    - kind: proximity_sensor
      id: PS12
      conveyor: main_track
      at: 0.45
      description: PS12 sees a casting at the quench stop.
    - kind: process_machine
      id: M34
      process: quenching
      holder: quench_hold
      position:
      - 0.45
      - 0.15
      duration: 2.0
      description: The quench tank (quenching) works on the casting at quench_hold.
    - kind: proximity_sensor
      id: PS13
      conveyor: main_track
      at: 0.7
      description: PS13 sees a casting at the exit.
    functions:
    - name: raise_alarm
      description: Tell a person about a problem that needs help.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - raise_alarm('stop stuck')
      effect:
        type: alert
    - name: hard_stop
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: no_op
      description: 'Do nothing for now: wait for the next event.'
      effect:
        type: no_action
    - name: release_queue_hold
      description: Open the queue stop for 2 seconds to let the casting go on.
      effect:
        type: holder_release
        component: queue_hold
    - name: release_quench_hold
      description: Open the quench stop for 2.5 seconds to let the casting go on.
      effect:
        type: holder_release
        component: quench_hold
    - name: quench_casting
      description: Let the quench tank quench the casting at quench_hold.
      params:
      - name: temp_c
        type: int
        description: Start temperature in degrees Celsius.
        min: 400
        max: 900
        typical:
        - 720
      examples:
      - quench_casting(650)
      effect:
        type: machine_run
        component: M34
      stamps:
      - result: quenching
        params:
        - temp_c
    events:
    - id: job_for
      trigger:
        kind: task_assigned
      text: 'Job for {{ module }}: {{ task }}.'
      source: Manager
      level: planning
      scopes:
      - Plant Control
    - id: job_in
      trigger:
        kind: task_assigned
      text: 'New job: {{ task }}.'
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
        function: hard_stop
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
        after: 150
      text: No progress for 150 seconds.
    - id: queue_open
      trigger:
        kind: outcome
        component: queue_hold
        outcome: released
      text: queue_hold is open.
    - id: queue_stuck
      trigger:
        kind: outcome
        component: queue_hold
        outcome: failed
      text: queue_hold fails to open.
    - id: at_queue
      trigger:
        kind: rising
        component: PS11
      text: A {{ object }} reaches the queue stop (PS11).
    - id: quench_open
      trigger:
        kind: outcome
        component: quench_hold
        outcome: released
      text: quench_hold is open.
    - id: quench_stuck
      trigger:
        kind: outcome
        component: quench_hold
        outcome: failed
      text: quench_hold does not open.
    - id: at_quench
      trigger:
        kind: rising
        component: PS12
      text: A {{ object }} reaches the quench stop (PS12).
    - id: quench_started
      trigger:
        kind: outcome
        function: quench_casting
        outcome: started
      text: The quench tank starts ({{ data.temp_c }}).
    - id: quench_done
      trigger:
        kind: outcome
        function: quench_casting
        outcome: finished
      text: The quench tank is done.
    - id: quench_failed
      trigger:
        kind: outcome
        function: quench_casting
        outcome: failed
      text: The quench tank failed.
    - id: at_exit
      trigger:
        kind: rising
        component: PS13
      text: A {{ object }} reaches the exit (PS13).
    expected_reactions:
      power_lost: raise_alarm('power lost')
      stalled: raise_alarm('no progress')
      queue_stuck: raise_alarm('queue stop stuck')
      quench_stuck: raise_alarm('quench stop stuck')
      quench_failed: raise_alarm('quench tank failure')
    sop:
    - name: finishing_unit
      title: One casting through the Finishing Unit
      done:
      - at_exit
      steps:
      - when: at_queue
        do: release_queue_hold()
        text: When PS11 sees a casting at the queue stop, open queue_hold to let it in.
      - when: at_quench
        do: quench_casting(720)
        text: Once PS12 sees the casting at the quench stop, quench it from 720 degrees C.
      - when: quench_done
        do: release_quench_hold()
        text: Once the quench tank is done, open quench_hold.
  pick_unit:
    name: Pick Unit
    role: responsible for setting every casting that reaches its pick stop onto a free place of the pallet
    capabilities:
    - stack the casting onto the pallet
    origin:
    - 0.8
    - 0.0
    task_start: with_previous
    component_intro: 'The Pick Unit has these parts:'
    components:
    - kind: conveyor
      id: pick_track
      start:
      - 0.0
      - 0.0
      end:
      - 0.5
      - 0.0
      speed: 0.15
      description: The pick belt pick_track brings the castings from the Finishing Unit to the pick stop.
    - kind: holder
      id: grip_hold
      conveyor: pick_track
      at: 0.35
      release_time: 2.0
      description: The grip stop grip_hold holds each casting until it is opened.
    - kind: proximity_sensor
      id: PS14
      conveyor: pick_track
      at: 0.35
      description: PS14 sees a casting at the grip stop.
    - kind: shelf_storage
      id: pallet
      origin:
      - 0.15
      - 0.33
      rows:
      - Z
      - W
      columns:
      - 1
      - 2
      - 3
      pitch: 0.08
      description: The pallet pallet has 6 places, Z_1 to W_3.
    - kind: robot_arm
      id: robot_arm_39
      base:
      - 0.35
      - 0.16
      storage: pallet
      positions:
        handover:
          holder: grip_hold
      pick_time: 2.0
      place_time: 1.0
      reset_time: 1.5
      description: The arm robot_arm_39 picks the casting at the handover and sets it onto a place of pallet.
    functions:
    - name: raise_alarm
      description: Tell a person about a problem that needs help.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - raise_alarm('stop stuck')
      effect:
        type: alert
    - name: hard_stop
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: no_op
      description: 'Do nothing for now: wait for the next event.'
      effect:
        type: no_action
    - name: release_grip_hold
      description: Open the grip stop for 2 seconds to let the casting go on.
      effect:
        type: holder_release
        component: grip_hold
    - name: query_pallet
      description: Find a free place on pallet.
      effect:
        type: query_free_shelf
        component: pallet
    - name: lift_casting
      description: Let the arm pick the casting at a position.
      params:
      - name: position
        type: string
        enum:
        - handover
        - Z_1
        - Z_2
        - Z_3
        - W_1
        - W_2
        - W_3
        description: '''handover'' or a place such as ''Z_1''.'
      examples:
      - lift_casting('handover')
      effect:
        type: arm_pick
        component: robot_arm_39
    - name: place_casting
      description: Let the arm set the casting it holds onto a position.
      params:
      - name: position
        type: string
        enum:
        - handover
        - Z_1
        - Z_2
        - Z_3
        - W_1
        - W_2
        - W_3
        description: '''handover'' or a place such as ''Z_1''.'
      examples:
      - place_casting('W_3')
      effect:
        type: arm_place
        component: robot_arm_39
    - name: park_robot_arm_39
      description: Move the arm back to its home pose.
      effect:
        type: arm_reset
        component: robot_arm_39
    events:
    - id: job_for
      trigger:
        kind: task_assigned
      text: 'Job for {{ module }}: {{ task }}.'
      source: Manager
      level: planning
      scopes:
      - Plant Control
    - id: job_in
      trigger:
        kind: task_assigned
      text: 'Job: {{ task }}.'
      source: Manager
      level: planning
    - id: call_made
      trigger:
        kind: call
      text: '{{ module }} calls {{ call }}.'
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
        function: hard_stop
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
        after: 150
      text: No progress for 150 seconds.
    - id: grip_open
      trigger:
        kind: outcome
        component: grip_hold
        outcome: released
      text: grip_hold is released.
    - id: grip_stuck
      trigger:
        kind: outcome
        component: grip_hold
        outcome: failed
      text: grip_hold does not open.
    - id: at_grip
      trigger:
        kind: rising
        component: PS14
      text: A {{ object }} reaches the grip stop (PS14).
    - id: place_free
      trigger:
        kind: outcome
        function: query_pallet
        outcome: found
      text: Place {{ data.position }} of pallet is free.
    - id: storage_full
      trigger:
        kind: outcome
        function: query_pallet
        outcome: none
      text: pallet is full.
    - id: picked
      trigger:
        kind: outcome
        function: lift_casting
        outcome: finished
      text: The arm holds the casting from {{ data.position }}.
    - id: pick_failed
      trigger:
        kind: outcome
        function: lift_casting
        outcome: failed
      text: The arm could not pick at {{ data.position }}.
    - id: placed
      trigger:
        kind: outcome
        function: place_casting
        outcome: finished
      text: The casting is on place {{ data.position }}.
    - id: place_failed
      trigger:
        kind: outcome
        function: place_casting
        outcome: failed
      text: The arm could not place at {{ data.position }}.
    - id: arm_home
      trigger:
        kind: outcome
        function: park_robot_arm_39
        outcome: finished
      text: The arm is home.
    interlocks:
    - id: arm_moving
      text: the arm is moving
      blocks:
      - lift_casting
      - place_casting
      - park_robot_arm_39
      on_calls:
      - lift_casting
      - place_casting
      - park_robot_arm_39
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
      grip_stuck: raise_alarm('grip stop blocked')
      storage_full: raise_alarm('pallet full')
      pick_failed: raise_alarm('arm pick failure')
      place_failed: raise_alarm('arm place error')
    sop:
    - name: pick_unit
      title: One casting through the Pick Unit
      done:
      - arm_home
      steps:
      - when: at_grip
        do: query_pallet()
        text: If PS14 sees a casting at the grip stop, find a free place on pallet.
      - when: place_free
        do: lift_casting('handover')
        text: When a free place is known, let the arm pick the casting at the handover.
      - when: picked
        do: place_casting('{{ memory.place_free.position }}')
        text: When the arm holds the casting, set it onto the free place.
      - when: placed
        do: park_robot_arm_39()
        text: When the casting is on its place, move the arm home.
planning_examples:
- order: process and stack two castings of motor bracket
  tasks:
  - module: finishing_unit
    task: process one casting of 'motor bracket'
  - module: pick_unit
    task: stack the casting onto the pallet
  - module: finishing_unit
    task: process one casting of 'motor bracket'
  - module: pick_unit
    task: stack the casting onto the pallet
agents:
  finishing_unit_operator:
    role: operator
    module: finishing_unit
    model: default
  pick_unit_operator:
    role: operator
    module: pick_unit
    model: default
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
