# Plant variant gen_line_2_v2502 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_line_2_v2502
  description: A generated plant of family 'line' (seed 2) that handles jars.
  clock_start: '13:45:00'
  prompts: ../../../../prompts
  manager_scope: Plant Control
models:
  default: local/gemma3-270m
objects:
  jar:
    id_prefix: jar
    shape: cylinder
modules:
  jar_cell:
    name: Jar Cell
    role: responsible for taking one jar at a time through its stations
    capabilities:
    - process one jar of '<product>'
    component_intro: 'The Jar Cell has these parts:'
    components:
    - kind: conveyor
      id: main_track
      start:
      - 0.0
      - 0.0
      end:
      - 1.85
      - 0.0
      speed: 0.08
      description: The main belt main_track runs all the time and carries the jars past the stops.
      feeds: outfeed_track
    - kind: holder
      id: K24
      conveyor: main_track
      at: 0.15
      release_time: 1.5
      description: The queue stop K24 holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN12
      conveyor: main_track
      at: 0.15
      description: SN12 sees a jar at the queue stop.
    - kind: holder
      id: K26
      conveyor: main_track
      at: 0.5
      release_time: 2.5
      description: The heat stop K26 holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN13
      conveyor: main_track
      at: 0.5
      description: SN13 sees a jar at the heat stop.
    - kind: process_machine
      id: M28
      process: pasteurising
      holder: K26
      position:
      - 0.5
      - -0.15
      duration: 2.0
      description: The pasteuriser (pasteurising) works on the jar at K26.
    - kind: holder
      id: K29
      conveyor: main_track
      at: 0.85
      release_time: 2.0
      description: The lid stop K29 holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN14
      conveyor: main_track
      at: 0.85
      description: SN14 sees a jar at the lid stop.
    - kind: process_machine
      id: M32
      process: lidding
      holder: K29
      position:
      - 0.85
      - 0.15
      duration: 4.0
      description: The lidder (lidding) works on the jar at K29.
    - kind: holder
      id: K35
      conveyor: main_track
      at: 1.2
      release_time: 2.0
      description: The label stop K35 holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN15
      conveyor: main_track
      at: 1.2
      description: SN15 sees a jar at the label stop.
    - kind: process_machine
      id: M38
      process: labelling
      holder: K35
      position:
      - 1.2
      - 0.15
      duration: 5.0
      description: The labeller (labelling) works on the jar at K35.
    - kind: holder
      id: K40
      conveyor: main_track
      at: 1.55
      release_time: 1.5
      description: The level check stop K40 holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN16
      conveyor: main_track
      at: 1.55
      description: SN16 sees a jar at the level check stop.
    - kind: process_machine
      id: M41
      process: level_check
      holder: K40
      position:
      - 1.55
      - 0.15
      description: The level camera checks the jar at K40 (the level check).
    - kind: conveyor
      id: outfeed_track
      start:
      - 1.9
      - 0.0
      end:
      - 2.5
      - 0.0
      speed: 0.15
      description: The outfeed belt outfeed_track takes the finished jars away; it moves only when it is run.
    - kind: proximity_sensor
      id: SN17
      conveyor: outfeed_track
      at: 0.03
      range: 0.03
      description: SN17 sees a jar at the outfeed.
    functions:
    - name: signal_fault
      description: Tell a person about a problem that needs help.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - signal_fault('machine fault')
      effect:
        type: alert
    - name: freeze_cell
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: standby
      description: 'Do nothing for now: wait for the next event.'
      effect:
        type: no_action
    - name: drop_K24
      description: Open the queue stop for 1.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: K24
    - name: drop_K26
      description: Open the heat stop for 2.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: K26
    - name: heat_jar_now
      description: Let the pasteuriser heat the jar at K26.
      params:
      - name: temp_c
        type: int
        description: Core temperature in degrees Celsius.
        min: 70
        max: 95
        typical:
        - 74
      - name: hold_s
        type: int
        description: Holding time in seconds.
        min: 10
        max: 60
        typical:
        - 15
      examples:
      - heat_jar_now(74, 15)
      effect:
        type: machine_run
        component: M28
      stamps:
      - result: pasteurising
        params:
        - temp_c
        - hold_s
    - name: M28_verify_jar
      description: Verify that the jar at K26 may be processed by the pasteuriser.
      effect:
        type: machine_check
        component: M28
    - name: M28_status
      description: Report whether the pasteuriser is ready.
      effect:
        type: machine_status
        component: M28
    - name: drop_K29
      description: Open the lid stop for 2 seconds to let the jar go on.
      effect:
        type: holder_release
        component: K29
    - name: close_jar_now
      description: Let the lidder close the jar at K29.
      params:
      - name: torque_ncm
        type: int
        description: Closing torque in newton centimetres.
        min: 60
        max: 240
        typical:
        - 190
      examples:
      - close_jar_now(190)
      effect:
        type: machine_run
        component: M32
      stamps:
      - result: lidding
        params:
        - torque_ncm
    - name: M32_verify_jar
      description: Verify that the jar at K29 may be processed by the lidder.
      effect:
        type: machine_check
        component: M32
    - name: M32_status
      description: Report whether the lidder is ready.
      effect:
        type: machine_status
        component: M32
    - name: drop_K35
      description: Open the label stop for 2 seconds to let the jar go on.
      effect:
        type: holder_release
        component: K35
    - name: label_jar_now
      description: Let the labeller label the jar at K35.
      params:
      - name: side
        type: string
        description: Where the label goes.
        enum:
        - front
        - back
        - wrap
      examples:
      - label_jar_now('front')
      effect:
        type: machine_run
        component: M38
      stamps:
      - result: labelling
        params:
        - side
    - name: drop_K40
      description: Open the level check stop for 1.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: K40
    - name: check_jar
      description: Let the level camera check the jar at K40.
      effect:
        type: machine_check
        component: M41
    - name: run_outfeed_track
      description: Run the outfeed belt for some seconds.
      params:
      - name: direction
        type: string
        enum:
        - forward
        - reverse
      - name: time
        type: float
        min: 0.5
        max: 30
        typical:
        - 3
      examples:
      - run_outfeed_track('forward', 3)
      effect:
        type: conveyor_run
        component: outfeed_track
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
        function: signal_fault
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: freeze_cell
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
        after: 90
      text: No progress for 90 seconds.
    - id: queue_open
      trigger:
        kind: outcome
        component: K24
        outcome: released
      text: K24 is open.
    - id: queue_stuck
      trigger:
        kind: outcome
        component: K24
        outcome: failed
      text: K24 does not open.
    - id: at_queue
      trigger:
        kind: rising
        component: SN12
      text: SN12 sees a {{ object }} at the queue stop.
    - id: heat_open
      trigger:
        kind: outcome
        component: K26
        outcome: released
      text: K26 is open.
    - id: heat_stuck
      trigger:
        kind: outcome
        component: K26
        outcome: failed
      text: K26 does not open.
    - id: at_heat
      trigger:
        kind: rising
        component: SN13
      text: SN13 sees a {{ object }} at the heat stop.
    - id: heat_started
      trigger:
        kind: outcome
        function: heat_jar_now
        outcome: started
      text: The pasteuriser starts ({{ data.temp_c }} {{ data.hold_s }}).
    - id: heat_done
      trigger:
        kind: outcome
        function: heat_jar_now
        outcome: finished
      text: The pasteuriser is done.
    - id: heat_failed
      trigger:
        kind: outcome
        function: heat_jar_now
        outcome: failed
      text: The pasteuriser failed.
    - id: heat_verified
      trigger:
        kind: outcome
        function: M28_verify_jar
        outcome: verified
      text: The jar is verified for the pasteuriser.
    - id: heat_not_verified
      trigger:
        kind: outcome
        function: M28_verify_jar
        outcome: not_verified
      text: The jar may not be processed by the pasteuriser.
    - id: heat_ready
      trigger:
        kind: outcome
        function: M28_status
        outcome: ready
      text: The pasteuriser is ready.
    - id: heat_not_ready
      trigger:
        kind: outcome
        function: M28_status
        outcome: not_ready
      text: The pasteuriser is not ready.
    - id: lid_open
      trigger:
        kind: outcome
        component: K29
        outcome: released
      text: K29 is open.
    - id: lid_stuck
      trigger:
        kind: outcome
        component: K29
        outcome: failed
      text: K29 does not open.
    - id: at_lid
      trigger:
        kind: rising
        component: SN14
      text: SN14 sees a {{ object }} at the lid stop.
    - id: lid_started
      trigger:
        kind: outcome
        function: close_jar_now
        outcome: started
      text: The lidder starts ({{ data.torque_ncm }}).
    - id: lid_done
      trigger:
        kind: outcome
        function: close_jar_now
        outcome: finished
      text: The lidder is done.
    - id: lid_failed
      trigger:
        kind: outcome
        function: close_jar_now
        outcome: failed
      text: The lidder failed.
    - id: lid_verified
      trigger:
        kind: outcome
        function: M32_verify_jar
        outcome: verified
      text: The jar is verified for the lidder.
    - id: lid_not_verified
      trigger:
        kind: outcome
        function: M32_verify_jar
        outcome: not_verified
      text: The jar may not be processed by the lidder.
    - id: lid_ready
      trigger:
        kind: outcome
        function: M32_status
        outcome: ready
      text: The lidder is ready.
    - id: lid_not_ready
      trigger:
        kind: outcome
        function: M32_status
        outcome: not_ready
      text: The lidder is not ready.
    - id: label_open
      trigger:
        kind: outcome
        component: K35
        outcome: released
      text: K35 is open.
    - id: label_stuck
      trigger:
        kind: outcome
        component: K35
        outcome: failed
      text: K35 does not open.
    - id: at_label
      trigger:
        kind: rising
        component: SN15
      text: SN15 sees a {{ object }} at the label stop.
    - id: label_started
      trigger:
        kind: outcome
        function: label_jar_now
        outcome: started
      text: The labeller starts ({{ data.side }}).
    - id: label_done
      trigger:
        kind: outcome
        function: label_jar_now
        outcome: finished
      text: The labeller is done.
    - id: label_failed
      trigger:
        kind: outcome
        function: label_jar_now
        outcome: failed
      text: The labeller failed.
    - id: level_check_open
      trigger:
        kind: outcome
        component: K40
        outcome: released
      text: K40 is open.
    - id: level_check_stuck
      trigger:
        kind: outcome
        component: K40
        outcome: failed
      text: K40 does not open.
    - id: at_level_check
      trigger:
        kind: rising
        component: SN16
      text: SN16 sees a {{ object }} at the level check stop.
    - id: check_ok
      trigger:
        kind: outcome
        function: check_jar
        outcome: verified
      text: The jar passes the level check.
    - id: check_bad
      trigger:
        kind: outcome
        function: check_jar
        outcome: not_verified
      text: The jar fails the level check.
    - id: outfeed_running
      trigger:
        kind: outcome
        component: outfeed_track
        outcome: started
      text: outfeed_track runs for {{ data.time }} seconds.
      source: Operator
    - id: outfeed_stopped
      trigger:
        kind: outcome
        component: outfeed_track
        outcome: stopped
      text: outfeed_track has stopped.
    - id: outfeed_failed
      trigger:
        kind: outcome
        component: outfeed_track
        outcome: failed
      text: outfeed_track does not move.
    - id: on_outfeed
      trigger:
        kind: rising
        component: SN17
      text: SN17 sees a {{ object }} at the outfeed.
    expected_reactions:
      power_lost: signal_fault('power lost')
      stalled: signal_fault('no progress')
      queue_stuck: signal_fault('queue stop stuck')
      heat_stuck: signal_fault('heat stop stuck')
      heat_failed: signal_fault('pasteuriser failure')
      heat_not_verified: signal_fault('jar not verified')
      heat_not_ready: signal_fault('pasteuriser not ready')
      lid_stuck: signal_fault('lid stop stuck')
      lid_failed: signal_fault('lidder failure')
      lid_not_verified: signal_fault('jar not verified')
      lid_not_ready: signal_fault('lidder not ready')
      label_stuck: signal_fault('label stop stuck')
      label_failed: signal_fault('labeller failure')
      level_check_stuck: signal_fault('level check stop stuck')
      check_bad: signal_fault('jar failed the level check')
      outfeed_failed: signal_fault('outfeed belt stuck')
    sop:
    - name: jar_cell
      title: One jar through the Jar Cell
      done:
      - outfeed_stopped
      steps:
      - when: at_queue
        do: drop_K24()
        text: When SN12 sees a jar at the queue stop, open K24 to let it in.
      - when: at_heat
        do: M28_status()
        text: When SN13 sees the jar at the heat stop, check the status of the pasteuriser.
      - when: heat_ready
        do: M28_verify_jar()
        text: When the pasteuriser is ready, verify that it may be processed.
      - when: heat_verified
        do: heat_jar_now(86, 40)
        text: When the jar is verified, heat it to 86 degrees C and for 40 s.
      - when: heat_done
        do: drop_K26()
        text: When the pasteuriser is done, open K26.
      - when: at_lid
        do: M32_verify_jar()
        text: When SN14 sees the jar at the lid stop, verify that it may be processed.
      - when: lid_verified
        do: M32_status()
        text: When the jar is verified, check the status of the lidder.
      - when: lid_ready
        do: close_jar_now(180)
        text: When the lidder is ready, close its lid at 180 Ncm.
      - when: lid_done
        do: drop_K29()
        text: When the lidder is done, open K29.
      - when: at_label
        do: label_jar_now('back')
        text: When SN15 sees the jar at the label stop, label it on the back side.
      - when: label_done
        do: drop_K35()
        text: When the labeller is done, open K35.
      - when: at_level_check
        do: check_jar()
        text: When SN16 sees the jar at the level check stop, let the level camera check it.
      - when: check_ok
        do: drop_K40()
        text: When the jar passes the level check, open K40.
      - when: on_outfeed
        do: run_outfeed_track('forward', 9)
        text: When SN17 sees the jar on the outfeed, run outfeed_track forward for 9 seconds.
planning_examples:
- order: process two jars of grain mustard
  tasks:
  - module: jar_cell
    task: process one jar of 'grain mustard'
  - module: jar_cell
    task: process one jar of 'grain mustard'
agents:
  jar_cell_operator:
    role: operator
    module: jar_cell
    model: default
    history: 86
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
