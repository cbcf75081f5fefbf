# Plant variant gen_line_1_v501 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_line_1_v501
  description: A generated plant of family 'line' (seed 1) that handles jars.
  clock_start: 08:00:00
  prompts: ../../../../prompts
  manager_scope: Line Office
models:
  default: local/gemma3-270m
objects:
  jar:
    id_prefix: jar
    shape: cylinder
modules:
  jar_line:
    name: Jar Line
    role: responsible for taking one jar at a time through its stations
    capabilities:
    - process one jar of '<product>'
    component_intro: 'The Jar Line has these parts:'
    components:
    - kind: conveyor
      id: main_belt
      start:
      - 0.0
      - 0.0
      end:
      - 0.7
      - 0.0
      speed: 0.08
      description: The main belt main_belt runs all the time and carries the jars past the stops.
      feeds: outfeed_belt
    - kind: holder
      id: stop_d
      conveyor: main_belt
      at: 0.15
      release_time: 1.5
      description: The inlet stop stop_d holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN13
      conveyor: main_belt
      at: 0.15
      description: SN13 sees a jar at the inlet stop.
    - kind: holder
      id: stop_e
      conveyor: main_belt
      at: 0.4
      release_time: 1.5
      description: The label stop stop_e holds each jar until it is opened.
    - kind: proximity_sensor
      id: SN14
      conveyor: main_belt
      at: 0.4
      description: SN14 sees a jar at the label stop.
    - kind: process_machine
      id: M37
      process: labelling
      holder: stop_e
      position:
      - 0.4
      - -0.15
      duration: 5.0
      description: The labeller (labelling) works on the jar at stop_e.
    - kind: conveyor
      id: outfeed_belt
      start:
      - 0.75
      - 0.0
      end:
      - 1.35
      - 0.0
      speed: 0.2
      description: The outfeed belt outfeed_belt takes the finished jars away; it moves only when it is run.
    - kind: proximity_sensor
      id: SN15
      conveyor: outfeed_belt
      at: 0.03
      range: 0.03
      description: SN15 sees a jar at the outfeed.
    functions:
    - name: alert_shift_lead
      description: Ask a human for help with a problem.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - alert_shift_lead('machine fault')
      effect:
        type: alert
    - name: hard_stop
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: keep_waiting
      description: 'Do nothing for now: wait for the next event.'
      effect:
        type: no_action
    - name: lower_stop_d
      description: Open the inlet stop for 1.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: stop_d
    - name: lower_stop_e
      description: Open the label stop for 1.5 seconds to let the jar go on.
      effect:
        type: holder_release
        component: stop_e
    - name: M37_cycle
      description: Let the labeller label the jar at stop_e.
      params:
      - name: side
        type: string
        description: Where the label goes.
        enum:
        - front
        - back
        - wrap
      examples:
      - M37_cycle('front')
      effect:
        type: machine_run
        component: M37
      stamps:
      - result: labelling
        params:
        - side
    - name: M37_verify_jar
      description: Verify that the jar at stop_e may be processed by the labeller.
      effect:
        type: machine_check
        component: M37
    - name: M37_status
      description: Report whether the labeller is ready.
      effect:
        type: machine_status
        component: M37
    - name: outfeed_belt_run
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
        - 4
      examples:
      - outfeed_belt_run('forward', 2)
      effect:
        type: conveyor_run
        component: outfeed_belt
    events:
    - id: job_for
      trigger:
        kind: task_assigned
      text: 'Job for {{ module }}: {{ task }}.'
      source: Manager
      level: planning
      scopes:
      - Line Office
    - id: job_in
      trigger:
        kind: task_assigned
      text: 'New job: {{ task }}.'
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
        function: alert_shift_lead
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
    - id: inlet_open
      trigger:
        kind: outcome
        component: stop_d
        outcome: released
      text: stop_d is open.
    - id: inlet_stuck
      trigger:
        kind: outcome
        component: stop_d
        outcome: failed
      text: stop_d does not open.
    - id: at_inlet
      trigger:
        kind: rising
        component: SN13
      text: A {{ object }} reaches the inlet stop (SN13).
    - id: label_open
      trigger:
        kind: outcome
        component: stop_e
        outcome: released
      text: stop_e is open.
    - id: label_stuck
      trigger:
        kind: outcome
        component: stop_e
        outcome: failed
      text: stop_e does not open.
    - id: at_label
      trigger:
        kind: rising
        component: SN14
      text: A {{ object }} reaches the label stop (SN14).
    - id: label_started
      trigger:
        kind: outcome
        function: M37_cycle
        outcome: started
      text: The labeller starts ({{ data.side }}).
    - id: label_done
      trigger:
        kind: outcome
        function: M37_cycle
        outcome: finished
      text: The labeller is done.
    - id: label_failed
      trigger:
        kind: outcome
        function: M37_cycle
        outcome: failed
      text: The labeller failed.
    - id: label_verified
      trigger:
        kind: outcome
        function: M37_verify_jar
        outcome: verified
      text: The jar is verified for the labeller.
    - id: label_not_verified
      trigger:
        kind: outcome
        function: M37_verify_jar
        outcome: not_verified
      text: The jar may not be processed by the labeller.
    - id: label_ready
      trigger:
        kind: outcome
        function: M37_status
        outcome: ready
      text: The labeller is ready.
    - id: label_not_ready
      trigger:
        kind: outcome
        function: M37_status
        outcome: not_ready
      text: The labeller is not ready.
    - id: outfeed_running
      trigger:
        kind: outcome
        component: outfeed_belt
        outcome: started
      text: outfeed_belt runs for {{ data.time }} seconds.
      source: Operator
    - id: outfeed_stopped
      trigger:
        kind: outcome
        component: outfeed_belt
        outcome: stopped
      text: outfeed_belt has stopped.
    - id: outfeed_failed
      trigger:
        kind: outcome
        component: outfeed_belt
        outcome: failed
      text: outfeed_belt does not move.
    - id: on_outfeed
      trigger:
        kind: rising
        component: SN15
      text: A {{ object }} reaches the outfeed (SN15).
    expected_reactions:
      power_lost: alert_shift_lead('power lost')
      stalled: alert_shift_lead('no progress')
      inlet_stuck: alert_shift_lead('inlet stop stuck')
      label_stuck: alert_shift_lead('label stop stuck')
      label_failed: alert_shift_lead('labeller failure')
      label_not_verified: alert_shift_lead('jar not verified')
      label_not_ready: alert_shift_lead('labeller not ready')
      outfeed_failed: alert_shift_lead('outfeed belt stuck')
    sop:
    - name: jar_line
      title: One jar through the Jar Line
      done:
      - outfeed_stopped
      steps:
      - when: at_inlet
        do: lower_stop_d()
        text: When SN13 sees a jar at the inlet stop, open stop_d to let it in.
      - when: at_label
        do: M37_status()
        text: When SN14 sees the jar at the label stop, check the status of the labeller.
      - when: label_ready
        do: M37_verify_jar()
        text: When the labeller is ready, verify that it may be processed.
      - when: label_verified
        do: M37_cycle('wrap')
        text: When the jar is verified, label it on the wrap side.
      - when: label_done
        do: lower_stop_e()
        text: When the labeller is done, open stop_e.
      - when: on_outfeed
        do: outfeed_belt_run('forward', 8)
        text: When SN15 sees the jar on the outfeed, run outfeed_belt forward for 8 seconds.
planning_examples:
- order: process two jars of grain mustard
  tasks:
  - module: jar_line
    task: process one jar of 'grain mustard'
  - module: jar_line
    task: process one jar of 'grain mustard'
agents:
  jar_line_operator:
    role: operator
    module: jar_line
    model: default
    history: 44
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
