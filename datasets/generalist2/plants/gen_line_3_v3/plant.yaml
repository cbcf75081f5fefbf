# Plant variant gen_line_3_v3 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_line_3_v3
  description: A generated plant of family 'line' (seed 3) that handles crates.
  clock_start: 08:00:00
  prompts: ../../../../prompts
  manager_scope: Dispatch Desk
models:
  default: local/gemma3-270m
objects:
  crate:
    id_prefix: crate
    shape: box
modules:
  crate_cell:
    name: Crate Area
    role: responsible for taking one crate at a time through its stations
    capabilities:
    - process one crate of '<product>'
    component_intro: 'The Crate Area has these parts:'
    components:
    - kind: conveyor
      id: belt_a
      start:
      - 0.0
      - 0.0
      end:
      - 0.95
      - 0.0
      speed: 0.1
      description: The main belt belt_a runs all the time and carries the crates past the stops.
      feeds: outfeed_track
    - kind: holder
      id: stop_1
      conveyor: belt_a
      at: 0.15
      release_time: 1.5
      description: The buffer stop stop_1 holds each crate until it is opened.
    - kind: proximity_sensor
      id: S30
      conveyor: belt_a
      at: 0.15
      description: S30 sees a crate at the buffer stop.
    - kind: holder
      id: stop_2
      conveyor: belt_a
      at: 0.4
      release_time: 2.0
      description: The wrap stop stop_2 holds each crate until it is opened.
    - kind: proximity_sensor
      id: S20
      conveyor: belt_a
      at: 0.4
      description: S20 sees a crate at the wrap stop.
    - kind: process_machine
      id: U22
      process: wrapping
      holder: stop_2
      position:
      - 0.4
      - 0.15
      duration: 5.0
      description: The wrapper (wrapping) works on the crate at stop_2.
    - kind: holder
      id: weighing_stop
      conveyor: belt_a
      at: 0.65
      release_time: 2.5
      description: The weighing stop weighing_stop holds each crate until it is opened.
    - kind: proximity_sensor
      id: S10
      conveyor: belt_a
      at: 0.65
      description: S10 sees a crate at the weighing stop.
    - kind: process_machine
      id: U25
      process: weight_check
      holder: weighing_stop
      position:
      - 0.65
      - -0.15
      description: The scale checks the crate at weighing_stop (the weight check).
    - kind: conveyor
      id: outfeed_track
      start:
      - 1.0
      - 0.0
      end:
      - 1.3
      - 0.0
      speed: 0.2
      description: The outfeed belt outfeed_track takes the finished crates away; it moves only when it is run.
    - kind: proximity_sensor
      id: S40
      conveyor: outfeed_track
      at: 0.03
      range: 0.03
      description: S40 sees a crate at the outfeed.
    functions:
    - name: summon_maintenance
      description: Tell a person about a problem that needs help.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - summon_maintenance('machine fault')
      effect:
        type: alert
    - name: halt_line
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: keep_waiting
      description: Nothing to do now (an object is on its way, a machine is busy).
      effect:
        type: no_action
    - name: free_buffer_stop
      description: Open the buffer stop for 1.5 seconds to let the crate go on.
      effect:
        type: holder_release
        component: stop_1
    - name: free_wrap_stop
      description: Open the wrap stop for 2 seconds to let the crate go on.
      effect:
        type: holder_release
        component: stop_2
    - name: wrap_crate_now
      description: Let the wrapper wrap the crate at stop_2.
      params:
      - name: turns
        type: int
        description: Turns of stretch film.
        min: 2
        max: 8
        typical:
        - 7
      examples:
      - wrap_crate_now(7)
      effect:
        type: machine_run
        component: U22
      stamps:
      - result: wrapping
        params:
        - turns
    - name: U22_confirm_crate
      description: Verify that the crate at stop_2 may be processed by the wrapper.
      effect:
        type: machine_check
        component: U22
    - name: U22_status
      description: Report whether the wrapper is ready.
      effect:
        type: machine_status
        component: U22
    - name: free_weighing_stop
      description: Open the weighing stop for 2.5 seconds to let the crate go on.
      effect:
        type: holder_release
        component: weighing_stop
    - name: test_crate
      description: Let the scale check the crate at weighing_stop.
      effect:
        type: machine_check
        component: U25
    - name: move_outfeed_track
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
        - 2
      examples:
      - move_outfeed_track('forward', 4)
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
      - Dispatch Desk
    - id: job_in
      trigger:
        kind: task_assigned
      text: 'Job: {{ task }}.'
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
        function: summon_maintenance
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: halt_line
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
    - id: buffer_open
      trigger:
        kind: outcome
        component: stop_1
        outcome: released
      text: stop_1 has opened.
    - id: buffer_stuck
      trigger:
        kind: outcome
        component: stop_1
        outcome: failed
      text: stop_1 is stuck.
    - id: at_buffer
      trigger:
        kind: rising
        component: S30
      text: S30 sees a {{ object }} at the buffer stop.
    - id: wrap_open
      trigger:
        kind: outcome
        component: stop_2
        outcome: released
      text: stop_2 is open.
    - id: wrap_stuck
      trigger:
        kind: outcome
        component: stop_2
        outcome: failed
      text: stop_2 does not open.
    - id: at_wrap
      trigger:
        kind: rising
        component: S20
      text: S20 reports a {{ object }} at the wrap stop.
    - id: wrap_started
      trigger:
        kind: outcome
        function: wrap_crate_now
        outcome: started
      text: The wrapper starts ({{ data.turns }}).
    - id: wrap_done
      trigger:
        kind: outcome
        function: wrap_crate_now
        outcome: finished
      text: The wrapper is done.
    - id: wrap_failed
      trigger:
        kind: outcome
        function: wrap_crate_now
        outcome: failed
      text: The wrapper failed.
    - id: wrap_verified
      trigger:
        kind: outcome
        function: U22_confirm_crate
        outcome: verified
      text: The crate is verified for the wrapper.
    - id: wrap_not_verified
      trigger:
        kind: outcome
        function: U22_confirm_crate
        outcome: not_verified
      text: The crate may not be processed by the wrapper.
    - id: wrap_ready
      trigger:
        kind: outcome
        function: U22_status
        outcome: ready
      text: The wrapper is ready.
    - id: wrap_not_ready
      trigger:
        kind: outcome
        function: U22_status
        outcome: not_ready
      text: The wrapper is not ready.
    - id: weighing_open
      trigger:
        kind: outcome
        component: weighing_stop
        outcome: released
      text: weighing_stop has opened.
    - id: weighing_stuck
      trigger:
        kind: outcome
        component: weighing_stop
        outcome: failed
      text: weighing_stop does not open.
    - id: at_weighing
      trigger:
        kind: rising
        component: S10
      text: S10 sees a {{ object }} at the weighing stop.
    - id: check_ok
      trigger:
        kind: outcome
        function: test_crate
        outcome: verified
      text: The crate leaves the weight check.
    - id: check_bad
      trigger:
        kind: outcome
        function: test_crate
        outcome: not_verified
      text: The crate fails the weight check.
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
        component: S40
      text: S40 detects a {{ object }} at the outfeed.
    expected_reactions:
      power_lost: summon_maintenance('power lost')
      stalled: summon_maintenance('no progress')
      buffer_stuck: summon_maintenance('buffer stop jammed')
      wrap_stuck: summon_maintenance('wrap stop stuck')
      wrap_failed: summon_maintenance('wrapper fault')
      wrap_not_verified: summon_maintenance('crate not accepted')
      wrap_not_ready: summon_maintenance('wrapper not available')
      weighing_stuck: summon_maintenance('weighing stop jammed')
      check_bad: summon_maintenance('crate failed the weight check')
      outfeed_failed: summon_maintenance('outfeed belt stuck')
    sop:
    - name: crate_cell
      title: One crate through the Crate Area
      done:
      - outfeed_stopped
      steps:
      - when: at_buffer
        do: free_buffer_stop()
        text: Once S30 sees a crate at the buffer stop, open stop_1 to let it in.
      - when: at_wrap
        do: U22_confirm_crate()
        text: When S20 sees the crate at the wrap stop, verify that it may be processed.
      - when: wrap_verified
        do: U22_status()
        text: When the crate is verified, check the status of the wrapper.
      - when: wrap_ready
        do: wrap_crate_now(2)
        text: When the wrapper is ready, wrap it with 2 turns of film.
      - when: wrap_done
        do: free_wrap_stop()
        text: After the wrapper is done, open stop_2.
      - when: at_weighing
        do: test_crate()
        text: As soon as S10 sees the crate at the weighing stop, let the scale check it.
      - when: check_ok
        do: free_weighing_stop()
        text: When the crate passes the weight check, open weighing_stop.
      - when: on_outfeed
        do: move_outfeed_track('forward', 3)
        text: As soon as S40 sees the crate on the outfeed, run outfeed_track forward for 3 seconds.
planning_examples:
- order: process two crates of carrots
  tasks:
  - module: crate_cell
    task: process one crate of 'carrots'
  - module: crate_cell
    task: process one crate of 'carrots'
agents:
  crate_cell_operator:
    role: operator
    module: crate_cell
    model: default
    history: 54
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
