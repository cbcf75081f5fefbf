# Plant variant gen_line_4_v2504 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_line_4_v2504
  description: A generated plant of family 'line' (seed 4) that handles jars.
  clock_start: '22:00:00'
  prompts: ../../../../prompts
  manager_scope: Dispatch Desk
models:
  default: local/gemma3-270m
objects:
  jar:
    id_prefix: jar
    shape: cylinder
modules:
  jar_unit:
    name: Jar Unit
    role: responsible for taking one jar at a time through its stations
    capabilities:
    - process one jar of '<product>'
    component_intro: 'The Jar Unit has these parts:'
    components:
    - kind: conveyor
      id: main_conveyor
      start:
      - 0.0
      - 0.0
      end:
      - 1.65
      - 0.0
      speed: 0.1
      description: The main belt main_conveyor runs all the time and carries the jars past the stops.
      feeds: outfeed_conveyor
    - kind: holder
      id: infeed_hold
      conveyor: main_conveyor
      at: 0.15
      release_time: 2.5
      description: The infeed stop infeed_hold holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN64
      conveyor: main_conveyor
      at: 0.15
      description: SN64 sees a jar at the infeed stop.
    - kind: holder
      id: lid_hold
      conveyor: main_conveyor
      at: 0.45
      release_time: 1.5
      description: The lid stop lid_hold holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN65
      conveyor: main_conveyor
      at: 0.45
      description: SN65 sees a jar at the lid stop.
    - kind: process_machine
      id: lidder
      process: lidding
      holder: lid_hold
      position:
      - 0.45
      - 0.15
      duration: 2.0
      description: The lidder (lidding) works on the jar at lid_hold.
    - kind: holder
      id: heat_hold
      conveyor: main_conveyor
      at: 0.75
      release_time: 1.5
      description: The heat stop heat_hold holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN66
      conveyor: main_conveyor
      at: 0.75
      description: SN66 sees a jar at the heat stop.
    - kind: process_machine
      id: pasteuriser
      process: pasteurising
      holder: heat_hold
      position:
      - 0.75
      - 0.15
      duration: 5.0
      description: The pasteuriser (pasteurising) works on the jar at heat_hold.
    - kind: holder
      id: dosing_hold
      conveyor: main_conveyor
      at: 1.05
      release_time: 2.0
      description: The dosing stop dosing_hold holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN67
      conveyor: main_conveyor
      at: 1.05
      description: SN67 sees a jar at the dosing stop.
    - kind: process_machine
      id: doser
      process: dosing
      holder: dosing_hold
      position:
      - 1.05
      - -0.15
      duration: 3.0
      description: The doser (dosing) works on the jar at dosing_hold.
    - kind: holder
      id: seal_test_hold
      conveyor: main_conveyor
      at: 1.35
      release_time: 2.0
      description: The seal test stop seal_test_hold holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN68
      conveyor: main_conveyor
      at: 1.35
      description: SN68 sees a jar at the seal test stop.
    - kind: process_machine
      id: seal_tester
      process: seal_check
      holder: seal_test_hold
      position:
      - 1.35
      - -0.15
      description: The seal tester checks the jar at seal_test_hold (the seal test).
    - kind: conveyor
      id: outfeed_conveyor
      start:
      - 1.7
      - 0.0
      end:
      - 2.1
      - 0.0
      speed: 0.2
      description: The outfeed belt outfeed_conveyor takes the finished jars away; it moves only when it is run.
    - kind: proximity_sensor
      id: SN69
      conveyor: outfeed_conveyor
      at: 0.03
      range: 0.03
      description: SN69 sees a jar at the outfeed.
    functions:
    - name: flag_issue
      description: Ask a human for help with a problem.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - flag_issue('belt jammed')
      effect:
        type: alert
    - name: halt_all
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: standby
      description: Nothing to do now (an object is on its way, a machine is busy).
      effect:
        type: no_action
    - name: infeed_hold_open
      description: Open the infeed stop for 2.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: infeed_hold
    - name: lid_hold_open
      description: Open the lid stop for 1.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: lid_hold
    - name: start_lidder
      description: Let the lidder close the jar at lid_hold.
      params:
      - name: torque_ncm
        type: int
        description: Closing torque in newton centimetres.
        min: 60
        max: 240
        typical:
        - 220
      examples:
      - start_lidder(220)
      effect:
        type: machine_run
        component: lidder
      stamps:
      - result: lidding
        params:
        - torque_ncm
    - name: lidder_verify_jar
      description: Verify that the jar at lid_hold may be processed by the lidder.
      effect:
        type: machine_check
        component: lidder
    - name: lidder_status
      description: Report whether the lidder is ready.
      effect:
        type: machine_status
        component: lidder
    - name: heat_hold_open
      description: Open the heat stop for 1.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: heat_hold
    - name: start_pasteuriser
      description: Let the pasteuriser heat the jar at heat_hold.
      params:
      - name: temp_c
        type: int
        description: Core temperature in degrees Celsius.
        min: 70
        max: 95
        typical:
        - 77
      - name: hold_s
        type: int
        description: Holding time in seconds.
        min: 10
        max: 60
        typical:
        - 50
      examples:
      - start_pasteuriser(77, 50)
      effect:
        type: machine_run
        component: pasteuriser
      stamps:
      - result: pasteurising
        params:
        - temp_c
        - hold_s
    - name: pasteuriser_verify_jar
      description: Verify that the jar at heat_hold may be processed by the pasteuriser.
      effect:
        type: machine_check
        component: pasteuriser
    - name: pasteuriser_status
      description: Report whether the pasteuriser is ready.
      effect:
        type: machine_status
        component: pasteuriser
    - name: dosing_hold_open
      description: Open the dosing stop for 2 seconds to let the jar go on.
      effect:
        type: holder_release
        component: dosing_hold
    - name: start_doser
      description: Let the doser dose the jar at dosing_hold.
      params:
      - name: fill_g
        type: int
        description: Mass to dose in grams.
        min: 150
        max: 900
        typical:
        - 600
      examples:
      - start_doser(600)
      effect:
        type: machine_run
        component: doser
      stamps:
      - result: dosing
        params:
        - fill_g
    - name: doser_verify_jar
      description: Verify that the jar at dosing_hold may be processed by the doser.
      effect:
        type: machine_check
        component: doser
    - name: doser_status
      description: Report whether the doser is ready.
      effect:
        type: machine_status
        component: doser
    - name: seal_test_hold_open
      description: Open the seal test stop for 2 seconds to let the jar go on.
      effect:
        type: holder_release
        component: seal_test_hold
    - name: seal_tester_test
      description: Let the seal tester check the jar at seal_test_hold.
      effect:
        type: machine_check
        component: seal_tester
    - name: start_outfeed_conveyor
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
      - start_outfeed_conveyor('forward', 3)
      effect:
        type: conveyor_run
        component: outfeed_conveyor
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
        function: flag_issue
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: halt_all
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
    - id: infeed_open
      trigger:
        kind: outcome
        component: infeed_hold
        outcome: released
      text: infeed_hold is open.
    - id: infeed_stuck
      trigger:
        kind: outcome
        component: infeed_hold
        outcome: failed
      text: infeed_hold does not open.
    - id: at_infeed
      trigger:
        kind: rising
        component: SN64
      text: 'SN64: a {{ object }} is at the infeed stop.'
    - id: lid_open
      trigger:
        kind: outcome
        component: lid_hold
        outcome: released
      text: lid_hold is open.
    - id: lid_stuck
      trigger:
        kind: outcome
        component: lid_hold
        outcome: failed
      text: lid_hold does not open.
    - id: at_lid
      trigger:
        kind: rising
        component: SN65
      text: 'SN65: a {{ object }} is at the lid stop.'
    - id: lid_started
      trigger:
        kind: outcome
        function: start_lidder
        outcome: started
      text: The lidder starts ({{ data.torque_ncm }}).
    - id: lid_done
      trigger:
        kind: outcome
        function: start_lidder
        outcome: finished
      text: The lidder is done.
    - id: lid_failed
      trigger:
        kind: outcome
        function: start_lidder
        outcome: failed
      text: The lidder failed.
    - id: lid_verified
      trigger:
        kind: outcome
        function: lidder_verify_jar
        outcome: verified
      text: The jar is verified for the lidder.
    - id: lid_not_verified
      trigger:
        kind: outcome
        function: lidder_verify_jar
        outcome: not_verified
      text: The jar may not be processed by the lidder.
    - id: lid_ready
      trigger:
        kind: outcome
        function: lidder_status
        outcome: ready
      text: The lidder is ready.
    - id: lid_not_ready
      trigger:
        kind: outcome
        function: lidder_status
        outcome: not_ready
      text: The lidder is not ready.
    - id: heat_open
      trigger:
        kind: outcome
        component: heat_hold
        outcome: released
      text: heat_hold is open.
    - id: heat_stuck
      trigger:
        kind: outcome
        component: heat_hold
        outcome: failed
      text: heat_hold does not open.
    - id: at_heat
      trigger:
        kind: rising
        component: SN66
      text: 'SN66: a {{ object }} is at the heat stop.'
    - id: heat_started
      trigger:
        kind: outcome
        function: start_pasteuriser
        outcome: started
      text: The pasteuriser starts ({{ data.temp_c }} {{ data.hold_s }}).
    - id: heat_done
      trigger:
        kind: outcome
        function: start_pasteuriser
        outcome: finished
      text: The pasteuriser is done.
    - id: heat_failed
      trigger:
        kind: outcome
        function: start_pasteuriser
        outcome: failed
      text: The pasteuriser failed.
    - id: heat_verified
      trigger:
        kind: outcome
        function: pasteuriser_verify_jar
        outcome: verified
      text: The jar is verified for the pasteuriser.
    - id: heat_not_verified
      trigger:
        kind: outcome
        function: pasteuriser_verify_jar
        outcome: not_verified
      text: The jar may not be processed by the pasteuriser.
    - id: heat_ready
      trigger:
        kind: outcome
        function: pasteuriser_status
        outcome: ready
      text: The pasteuriser is ready.
    - id: heat_not_ready
      trigger:
        kind: outcome
        function: pasteuriser_status
        outcome: not_ready
      text: The pasteuriser is not ready.
    - id: dosing_open
      trigger:
        kind: outcome
        component: dosing_hold
        outcome: released
      text: dosing_hold is open.
    - id: dosing_stuck
      trigger:
        kind: outcome
        component: dosing_hold
        outcome: failed
      text: dosing_hold does not open.
    - id: at_dosing
      trigger:
        kind: rising
        component: SN67
      text: 'SN67: a {{ object }} is at the dosing stop.'
    - id: dosing_started
      trigger:
        kind: outcome
        function: start_doser
        outcome: started
      text: The doser starts ({{ data.fill_g }}).
    - id: dosing_done
      trigger:
        kind: outcome
        function: start_doser
        outcome: finished
      text: The doser is done.
    - id: dosing_failed
      trigger:
        kind: outcome
        function: start_doser
        outcome: failed
      text: The doser failed.
    - id: dosing_verified
      trigger:
        kind: outcome
        function: doser_verify_jar
        outcome: verified
      text: The jar is verified for the doser.
    - id: dosing_not_verified
      trigger:
        kind: outcome
        function: doser_verify_jar
        outcome: not_verified
      text: The jar may not be processed by the doser.
    - id: dosing_ready
      trigger:
        kind: outcome
        function: doser_status
        outcome: ready
      text: The doser is ready.
    - id: dosing_not_ready
      trigger:
        kind: outcome
        function: doser_status
        outcome: not_ready
      text: The doser is not ready.
    - id: seal_test_open
      trigger:
        kind: outcome
        component: seal_test_hold
        outcome: released
      text: seal_test_hold is open.
    - id: seal_test_stuck
      trigger:
        kind: outcome
        component: seal_test_hold
        outcome: failed
      text: seal_test_hold does not open.
    - id: at_seal_test
      trigger:
        kind: rising
        component: SN68
      text: 'SN68: a {{ object }} is at the seal test stop.'
    - id: check_ok
      trigger:
        kind: outcome
        function: seal_tester_test
        outcome: verified
      text: The jar passes the seal test.
    - id: check_bad
      trigger:
        kind: outcome
        function: seal_tester_test
        outcome: not_verified
      text: The jar fails the seal test.
    - id: outfeed_running
      trigger:
        kind: outcome
        component: outfeed_conveyor
        outcome: started
      text: outfeed_conveyor runs for {{ data.time }} seconds.
      source: Operator
    - id: outfeed_stopped
      trigger:
        kind: outcome
        component: outfeed_conveyor
        outcome: stopped
      text: outfeed_conveyor has stopped.
    - id: outfeed_failed
      trigger:
        kind: outcome
        component: outfeed_conveyor
        outcome: failed
      text: outfeed_conveyor does not move.
    - id: on_outfeed
      trigger:
        kind: rising
        component: SN69
      text: 'SN69: a {{ object }} is at the outfeed.'
    expected_reactions:
      power_lost: flag_issue('power lost')
      stalled: flag_issue('no progress')
      infeed_stuck: flag_issue('infeed stop stuck')
      lid_stuck: flag_issue('lid stop stuck')
      lid_failed: flag_issue('lidder failure')
      lid_not_verified: flag_issue('jar not verified')
      lid_not_ready: flag_issue('lidder not ready')
      heat_stuck: flag_issue('heat stop stuck')
      heat_failed: flag_issue('pasteuriser failure')
      heat_not_verified: flag_issue('jar not verified')
      heat_not_ready: flag_issue('pasteuriser not ready')
      dosing_stuck: flag_issue('dosing stop stuck')
      dosing_failed: flag_issue('doser failure')
      dosing_not_verified: flag_issue('jar not verified')
      dosing_not_ready: flag_issue('doser not ready')
      seal_test_stuck: flag_issue('seal test stop stuck')
      check_bad: flag_issue('jar failed the seal test')
      outfeed_failed: flag_issue('outfeed belt stuck')
    sop:
    - name: jar_unit
      title: One jar through the Jar Unit
      done:
      - outfeed_stopped
      steps:
      - when: at_infeed
        do: infeed_hold_open()
        text: When SN64 sees a jar at the infeed stop, open infeed_hold to let it in.
      - when: at_lid
        do: lidder_verify_jar()
        text: When SN65 sees the jar at the lid stop, verify that it may be processed.
      - when: lid_verified
        do: lidder_status()
        text: When the jar is verified, check the status of the lidder.
      - when: lid_ready
        do: start_lidder(160)
        text: When the lidder is ready, close its lid at 160 Ncm.
      - when: lid_done
        do: lid_hold_open()
        text: When the lidder is done, open lid_hold.
      - when: at_heat
        do: pasteuriser_verify_jar()
        text: When SN66 sees the jar at the heat stop, verify that it may be processed.
      - when: heat_verified
        do: pasteuriser_status()
        text: When the jar is verified, check the status of the pasteuriser.
      - when: heat_ready
        do: start_pasteuriser(92, 25)
        text: When the pasteuriser is ready, heat it to 92 degrees C and for 25 s.
      - when: heat_done
        do: heat_hold_open()
        text: When the pasteuriser is done, open heat_hold.
      - when: at_dosing
        do: doser_status()
        text: When SN67 sees the jar at the dosing stop, check the status of the doser.
      - when: dosing_ready
        do: doser_verify_jar()
        text: When the doser is ready, verify that it may be processed.
      - when: dosing_verified
        do: start_doser(800)
        text: When the jar is verified, dose it with 800 g.
      - when: dosing_done
        do: dosing_hold_open()
        text: When the doser is done, open dosing_hold.
      - when: at_seal_test
        do: seal_tester_test()
        text: When SN68 sees the jar at the seal test stop, let the seal tester check it.
      - when: check_ok
        do: seal_test_hold_open()
        text: When the jar passes the seal test, open seal_test_hold.
      - when: on_outfeed
        do: start_outfeed_conveyor('forward', 7)
        text: When SN69 sees the jar on the outfeed, run outfeed_conveyor forward for 7 seconds.
planning_examples:
- order: process two jars of plum jam
  tasks:
  - module: jar_unit
    task: process one jar of 'plum jam'
  - module: jar_unit
    task: process one jar of 'plum jam'
agents:
  jar_unit_operator:
    role: operator
    module: jar_unit
    model: default
    history: 94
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
