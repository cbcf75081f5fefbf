# Plant variant gen_line_2_v2 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_line_2_v2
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
      id: CV2
      start:
      - 0.0
      - 0.0
      end:
      - 1.85
      - 0.0
      speed: 0.08
      description: The main belt CV2 runs all the time and carries the jars past the stops.
      feeds: outfeed_track
    - kind: holder
      id: clamp_d
      conveyor: CV2
      at: 0.15
      release_time: 1.5
      description: The queue stop clamp_d holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN12
      conveyor: CV2
      at: 0.15
      description: SN12 sees a jar at the queue stop.
    - kind: holder
      id: clamp_c
      conveyor: CV2
      at: 0.5
      release_time: 2.5
      description: The heat stop clamp_c holds each jar until it is opened.
    - kind: proximity_sensor
      id: S40
      conveyor: CV2
      at: 0.5
      description: S40 sees a jar at the heat stop.
    - kind: process_machine
      id: M28
      process: pasteurising
      holder: clamp_c
      position:
      - 0.5
      - -0.15
      duration: 2.0
      description: The pasteuriser (pasteurising) works on the jar at clamp_c.
    - kind: holder
      id: K29
      conveyor: CV2
      at: 0.85
      release_time: 2.0
      description: The lid stop K29 holds each jar until it is opened.
    - kind: proximity_sensor
      id: S30
      conveyor: CV2
      at: 0.85
      description: S30 sees a jar at the lid stop.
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
      id: clamp_b
      conveyor: CV2
      at: 1.2
      release_time: 2.0
      description: The label stop clamp_b holds each jar until it is opened.
    - kind: proximity_sensor
      id: S20
      conveyor: CV2
      at: 1.2
      description: S20 sees a jar at the label stop.
    - kind: process_machine
      id: M38
      process: labelling
      holder: clamp_b
      position:
      - 1.2
      - 0.15
      duration: 5.0
      description: The labeller (labelling) works on the jar at clamp_b.
    - kind: holder
      id: clamp_e
      conveyor: CV2
      at: 1.55
      release_time: 1.5
      description: The level check stop clamp_e holds each jar until it is opened.
    - kind: proximity_sensor
      id: S10
      conveyor: CV2
      at: 1.55
      description: S10 sees a jar at the level check stop.
    - kind: process_machine
      id: M41
      process: level_check
      holder: clamp_e
      position:
      - 1.55
      - 0.15
      description: The level camera checks the jar at clamp_e (the level check).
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
      id: S50
      conveyor: outfeed_track
      at: 0.03
      range: 0.03
      description: S50 sees a jar at the outfeed.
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
    - name: drop_clamp_d
      description: Open the queue stop for 1.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: clamp_d
    - name: drop_clamp_c
      description: Open the heat stop for 2.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: clamp_c
    - name: heat_jar_now
      description: Let the pasteuriser heat the jar at clamp_c.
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
    - name: M28_confirm_jar
      description: Verify that the jar at clamp_c may be processed by the pasteuriser.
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
    - name: M32_confirm_jar
      description: Verify that the jar at K29 may be processed by the lidder.
      effect:
        type: machine_check
        component: M32
    - name: M32_status
      description: Report whether the lidder is ready.
      effect:
        type: machine_status
        component: M32
    - name: drop_clamp_b
      description: Open the label stop for 2 seconds to let the jar go on.
      effect:
        type: holder_release
        component: clamp_b
    - name: label_jar_now
      description: Let the labeller label the jar at clamp_b.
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
    - name: drop_clamp_e
      description: Open the level check stop for 1.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: clamp_e
    - name: check_jar
      description: Let the level camera check the jar at clamp_e.
      effect:
        type: machine_check
        component: M41
    - name: start_outfeed_track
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
      - start_outfeed_track('forward', 3)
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
        component: clamp_d
        outcome: released
      text: clamp_d is released.
    - id: queue_stuck
      trigger:
        kind: outcome
        component: clamp_d
        outcome: failed
      text: clamp_d does not open.
    - id: at_queue
      trigger:
        kind: rising
        component: SN12
      text: SN12 detects a {{ object }} at the queue stop.
    - id: heat_open
      trigger:
        kind: outcome
        component: clamp_c
        outcome: released
      text: clamp_c is released.
    - id: heat_stuck
      trigger:
        kind: outcome
        component: clamp_c
        outcome: failed
      text: clamp_c does not open.
    - id: at_heat
      trigger:
        kind: rising
        component: S40
      text: S40 detects a {{ object }} at the heat stop.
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
        function: M28_confirm_jar
        outcome: verified
      text: The jar is verified for the pasteuriser.
    - id: heat_not_verified
      trigger:
        kind: outcome
        function: M28_confirm_jar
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
      text: K29 has opened.
    - id: lid_stuck
      trigger:
        kind: outcome
        component: K29
        outcome: failed
      text: K29 fails to open.
    - id: at_lid
      trigger:
        kind: rising
        component: S30
      text: S30 detects a {{ object }} at the lid stop.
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
        function: M32_confirm_jar
        outcome: verified
      text: The jar is verified for the lidder.
    - id: lid_not_verified
      trigger:
        kind: outcome
        function: M32_confirm_jar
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
        component: clamp_b
        outcome: released
      text: clamp_b has opened.
    - id: label_stuck
      trigger:
        kind: outcome
        component: clamp_b
        outcome: failed
      text: clamp_b fails to open.
    - id: at_label
      trigger:
        kind: rising
        component: S20
      text: S20 detects a {{ object }} at the label stop.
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
        component: clamp_e
        outcome: released
      text: clamp_e is open.
    - id: level_check_stuck
      trigger:
        kind: outcome
        component: clamp_e
        outcome: failed
      text: clamp_e is stuck.
    - id: at_level_check
      trigger:
        kind: rising
        component: S10
      text: S10 sees a {{ object }} at the level check stop.
    - id: check_ok
      trigger:
        kind: outcome
        function: check_jar
        outcome: verified
      text: The jar leaves the level check.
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
        component: S50
      text: S50 sees a {{ object }} at the outfeed.
    expected_reactions:
      power_lost: signal_fault('power lost')
      stalled: signal_fault('no progress')
      queue_stuck: signal_fault('queue stop stuck')
      heat_stuck: signal_fault('heat stop stuck')
      heat_failed: signal_fault('pasteuriser fault')
      heat_not_verified: signal_fault('jar not verified')
      heat_not_ready: signal_fault('pasteuriser unavailable')
      lid_stuck: signal_fault('lid stop jammed')
      lid_failed: signal_fault('lidder failure')
      lid_not_verified: signal_fault('jar not verified')
      lid_not_ready: signal_fault('lidder not available')
      label_stuck: signal_fault('label stop stuck')
      label_failed: signal_fault('labeller failure')
      level_check_stuck: signal_fault('level check stop stuck')
      check_bad: signal_fault('jar failed the level check')
      outfeed_failed: signal_fault('outfeed belt blocked')
    sop:
    - name: jar_cell
      title: One jar through the Jar Cell
      done:
      - outfeed_stopped
      steps:
      - when: at_queue
        do: drop_clamp_d()
        text: As soon as SN12 sees a jar at the queue stop, open clamp_d to let it in.
      - when: at_heat
        do: M28_confirm_jar()
        text: When S40 sees the jar at the heat stop, verify that it may be processed.
      - when: heat_verified
        do: M28_status()
        text: When the jar is verified, query the status of the pasteuriser.
      - when: heat_ready
        do: heat_jar_now(86, 40)
        text: When the pasteuriser is ready, heat it to 86 degrees C and for 40 s.
      - when: heat_done
        do: drop_clamp_c()
        text: When the pasteuriser is done, open clamp_c.
      - when: at_lid
        do: M32_status()
        text: When S30 sees the jar at the lid stop, query the status of the lidder.
      - when: lid_ready
        do: M32_confirm_jar()
        text: When the lidder is ready, verify that it may be processed.
      - when: lid_verified
        do: close_jar_now(180)
        text: When the jar is verified, close its lid at 180 Ncm.
      - when: lid_done
        do: drop_K29()
        text: As soon as the lidder is done, open K29.
      - when: at_label
        do: label_jar_now('back')
        text: When S20 sees the jar at the label stop, label it on the back side.
      - when: label_done
        do: drop_clamp_b()
        text: After the labeller is done, open clamp_b.
      - when: at_level_check
        do: check_jar()
        text: When S10 sees the jar at the level check stop, let the level camera check it.
      - when: check_ok
        do: drop_clamp_e()
        text: When the jar passes the level check, open clamp_e.
      - when: on_outfeed
        do: start_outfeed_track('forward', 9)
        text: When S50 sees the jar on the outfeed, run outfeed_track forward for 9 seconds.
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
