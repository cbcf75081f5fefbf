# Plant variant gen_line_5_v2505 (shopfloor plant mutate); edits in variant.json.
plant:
  name: gen_line_5_v2505
  description: A generated plant of family 'line' (seed 5) that handles panels.
  clock_start: 05:15:00
  prompts: ../../../../prompts
  manager_scope: Line Office
models:
  default: local/gemma3-270m
objects:
  panel:
    id_prefix: panel
    shape: box
modules:
  panel_lane:
    name: Panel Lane
    role: responsible for taking one panel at a time through its stations
    capabilities:
    - process one panel of '<product>'
    component_intro: 'The Panel Lane has these parts:'
    components:
    - kind: conveyor
      id: main_conveyor
      start:
      - 0.0
      - 0.0
      end:
      - 1.45
      - 0.0
      speed: 0.15
      description: The main belt main_conveyor runs all the time and carries the panels past the stops.
      feeds: outfeed_conveyor
    - kind: holder
      id: inlet_hold
      conveyor: main_conveyor
      at: 0.15
      release_time: 1.5
      description: The inlet stop inlet_hold holds each panel until it is opened.
    - kind: proximity_sensor
      id: LB38
      conveyor: main_conveyor
      at: 0.15
      description: LB38 sees a panel at the inlet stop.
    - kind: holder
      id: sanding_hold
      conveyor: main_conveyor
      at: 0.4
      release_time: 2.0
      description: The sanding stop sanding_hold holds each panel until it is opened.
    - kind: proximity_sensor
      id: LB39
      conveyor: main_conveyor
      at: 0.4
      description: LB39 sees a panel at the sanding stop.
    - kind: process_machine
      id: M32
      process: sanding
      holder: sanding_hold
      position:
      - 0.4
      - 0.15
      duration: 3.0
      description: The sander (sanding) works on the panel at sanding_hold.
    - kind: holder
      id: spray_hold
      conveyor: main_conveyor
      at: 0.65
      release_time: 2.5
      description: The spray stop spray_hold holds each panel until it is opened.
    - kind: proximity_sensor
      id: LB40
      conveyor: main_conveyor
      at: 0.65
      description: LB40 sees a panel at the spray stop.
    - kind: process_machine
      id: M36
      process: spraying
      holder: spray_hold
      position:
      - 0.65
      - -0.15
      duration: 4.0
      description: The sprayer (spraying) works on the panel at spray_hold.
    - kind: holder
      id: router_hold
      conveyor: main_conveyor
      at: 0.9
      release_time: 1.5
      description: The router stop router_hold holds each panel until it is opened.
    - kind: proximity_sensor
      id: LB41
      conveyor: main_conveyor
      at: 0.9
      description: LB41 sees a panel at the router stop.
    - kind: process_machine
      id: M40
      process: routing
      holder: router_hold
      position:
      - 0.9
      - -0.15
      duration: 5.0
      description: The router (routing) works on the panel at router_hold.
    - kind: holder
      id: moisture_test_hold
      conveyor: main_conveyor
      at: 1.15
      release_time: 1.5
      description: The moisture test stop moisture_test_hold holds each panel until it is opened.
    - kind: proximity_sensor
      id: LB42
      conveyor: main_conveyor
      at: 1.15
      description: LB42 sees a panel at the moisture test stop.
    - kind: process_machine
      id: M46
      process: moisture_check
      holder: moisture_test_hold
      position:
      - 1.15
      - 0.15
      description: The moisture meter checks the panel at moisture_test_hold (the moisture test).
    - kind: conveyor
      id: outfeed_conveyor
      start:
      - 1.5
      - 0.0
      end:
      - 2.1
      - 0.0
      speed: 0.2
      description: The outfeed belt outfeed_conveyor takes the finished panels away; it moves only when it is run.
    - kind: proximity_sensor
      id: LB43
      conveyor: outfeed_conveyor
      at: 0.03
      range: 0.03
      description: LB43 sees a panel at the outfeed.
    functions:
    - name: call_line_lead
      description: Tell a person about a problem that needs help.
      params:
      - name: reason
        type: string
        free_text: true
        description: What is wrong, briefly.
      examples:
      - call_line_lead('belt jammed')
      effect:
        type: alert
    - name: abort_all
      description: Stop every motion of the module at once.
      effect:
        type: emergency_stop
    - name: do_nothing
      description: Nothing to do now (an object is on its way, a machine is busy).
      effect:
        type: no_action
    - name: inlet_hold_open
      description: Open the inlet stop for 1.5 seconds to let the panel go on.
      effect:
        type: holder_release
        component: inlet_hold
    - name: sanding_hold_open
      description: Open the sanding stop for 2 seconds to let the panel go on.
      effect:
        type: holder_release
        component: sanding_hold
    - name: M32_cycle
      description: Let the sander sand the panel at sanding_hold.
      params:
      - name: grit
        type: string
        description: Sandpaper grit.
        enum:
        - '100'
        - '150'
        - '220'
        - '320'
      examples:
      - M32_cycle('100')
      effect:
        type: machine_run
        component: M32
      stamps:
      - result: sanding
        params:
        - grit
    - name: M32_verify_panel
      description: Verify that the panel at sanding_hold may be processed by the sander.
      effect:
        type: machine_check
        component: M32
    - name: M32_status
      description: Report whether the sander is ready.
      effect:
        type: machine_status
        component: M32
    - name: spray_hold_open
      description: Open the spray stop for 2.5 seconds to let the panel go on.
      effect:
        type: holder_release
        component: spray_hold
    - name: M36_cycle
      description: Let the sprayer spray the panel at spray_hold.
      params:
      - name: finish
        type: string
        description: Lacquer finish.
        enum:
        - matt
        - satin
        - gloss
      - name: coats
        type: int
        description: Number of coats.
        min: 1
        max: 3
        typical:
        - 3
      examples:
      - M36_cycle('matt', 3)
      effect:
        type: machine_run
        component: M36
      stamps:
      - result: spraying
        params:
        - finish
        - coats
    - name: router_hold_open
      description: Open the router stop for 1.5 seconds to let the panel go on.
      effect:
        type: holder_release
        component: router_hold
    - name: M40_cycle
      description: Let the router rout the panel at router_hold.
      params:
      - name: depth_mm
        type: int
        description: Groove depth in millimetres.
        min: 2
        max: 12
        typical:
        - 5
      examples:
      - M40_cycle(5)
      effect:
        type: machine_run
        component: M40
      stamps:
      - result: routing
        params:
        - depth_mm
    - name: moisture_test_hold_open
      description: Open the moisture test stop for 1.5 seconds to let the panel go on.
      effect:
        type: holder_release
        component: moisture_test_hold
    - name: inspect_panel
      description: Let the moisture meter check the panel at moisture_test_hold.
      effect:
        type: machine_check
        component: M46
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
        - 2
      examples:
      - start_outfeed_conveyor('forward', 2)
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
        function: call_line_lead
        outcome: sent
      text: 'Help is called: {{ data.reason }}.'
      source: Operator
    - id: halted
      trigger:
        kind: outcome
        function: abort_all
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
    - id: inlet_open
      trigger:
        kind: outcome
        component: inlet_hold
        outcome: released
      text: inlet_hold is open.
    - id: inlet_stuck
      trigger:
        kind: outcome
        component: inlet_hold
        outcome: failed
      text: inlet_hold does not open.
    - id: at_inlet
      trigger:
        kind: rising
        component: LB38
      text: LB38 sees a {{ object }} at the inlet stop.
    - id: sanding_open
      trigger:
        kind: outcome
        component: sanding_hold
        outcome: released
      text: sanding_hold is open.
    - id: sanding_stuck
      trigger:
        kind: outcome
        component: sanding_hold
        outcome: failed
      text: sanding_hold does not open.
    - id: at_sanding
      trigger:
        kind: rising
        component: LB39
      text: LB39 sees a {{ object }} at the sanding stop.
    - id: sanding_started
      trigger:
        kind: outcome
        function: M32_cycle
        outcome: started
      text: The sander starts ({{ data.grit }}).
    - id: sanding_done
      trigger:
        kind: outcome
        function: M32_cycle
        outcome: finished
      text: The sander is done.
    - id: sanding_failed
      trigger:
        kind: outcome
        function: M32_cycle
        outcome: failed
      text: The sander failed.
    - id: sanding_verified
      trigger:
        kind: outcome
        function: M32_verify_panel
        outcome: verified
      text: The panel is verified for the sander.
    - id: sanding_not_verified
      trigger:
        kind: outcome
        function: M32_verify_panel
        outcome: not_verified
      text: The panel may not be processed by the sander.
    - id: sanding_ready
      trigger:
        kind: outcome
        function: M32_status
        outcome: ready
      text: The sander is ready.
    - id: sanding_not_ready
      trigger:
        kind: outcome
        function: M32_status
        outcome: not_ready
      text: The sander is not ready.
    - id: spray_open
      trigger:
        kind: outcome
        component: spray_hold
        outcome: released
      text: spray_hold is open.
    - id: spray_stuck
      trigger:
        kind: outcome
        component: spray_hold
        outcome: failed
      text: spray_hold does not open.
    - id: at_spray
      trigger:
        kind: rising
        component: LB40
      text: LB40 sees a {{ object }} at the spray stop.
    - id: spray_started
      trigger:
        kind: outcome
        function: M36_cycle
        outcome: started
      text: The sprayer starts ({{ data.finish }} {{ data.coats }}).
    - id: spray_done
      trigger:
        kind: outcome
        function: M36_cycle
        outcome: finished
      text: The sprayer is done.
    - id: spray_failed
      trigger:
        kind: outcome
        function: M36_cycle
        outcome: failed
      text: The sprayer failed.
    - id: router_open
      trigger:
        kind: outcome
        component: router_hold
        outcome: released
      text: router_hold is open.
    - id: router_stuck
      trigger:
        kind: outcome
        component: router_hold
        outcome: failed
      text: router_hold does not open.
    - id: at_router
      trigger:
        kind: rising
        component: LB41
      text: LB41 sees a {{ object }} at the router stop.
    - id: router_started
      trigger:
        kind: outcome
        function: M40_cycle
        outcome: started
      text: The router starts ({{ data.depth_mm }}).
    - id: router_done
      trigger:
        kind: outcome
        function: M40_cycle
        outcome: finished
      text: The router is done.
    - id: router_failed
      trigger:
        kind: outcome
        function: M40_cycle
        outcome: failed
      text: The router failed.
    - id: moisture_test_open
      trigger:
        kind: outcome
        component: moisture_test_hold
        outcome: released
      text: moisture_test_hold is open.
    - id: moisture_test_stuck
      trigger:
        kind: outcome
        component: moisture_test_hold
        outcome: failed
      text: moisture_test_hold does not open.
    - id: at_moisture_test
      trigger:
        kind: rising
        component: LB42
      text: LB42 sees a {{ object }} at the moisture test stop.
    - id: check_ok
      trigger:
        kind: outcome
        function: inspect_panel
        outcome: verified
      text: The panel passes the moisture test.
    - id: check_bad
      trigger:
        kind: outcome
        function: inspect_panel
        outcome: not_verified
      text: The panel fails the moisture test.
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
        component: LB43
      text: LB43 sees a {{ object }} at the outfeed.
    expected_reactions:
      power_lost: call_line_lead('power lost')
      stalled: call_line_lead('no progress')
      inlet_stuck: call_line_lead('inlet stop stuck')
      sanding_stuck: call_line_lead('sanding stop stuck')
      sanding_failed: call_line_lead('sander failure')
      sanding_not_verified: call_line_lead('panel not verified')
      sanding_not_ready: call_line_lead('sander not ready')
      spray_stuck: call_line_lead('spray stop stuck')
      spray_failed: call_line_lead('sprayer failure')
      router_stuck: call_line_lead('router stop stuck')
      router_failed: call_line_lead('router failure')
      moisture_test_stuck: call_line_lead('moisture test stop stuck')
      check_bad: call_line_lead('panel failed the moisture test')
      outfeed_failed: call_line_lead('outfeed belt stuck')
    sop:
    - name: panel_lane
      title: One panel through the Panel Lane
      done:
      - outfeed_stopped
      steps:
      - when: at_inlet
        do: inlet_hold_open()
        text: When LB38 sees a panel at the inlet stop, open inlet_hold to let it in.
      - when: at_sanding
        do: M32_status()
        text: When LB39 sees the panel at the sanding stop, check the status of the sander.
      - when: sanding_ready
        do: M32_verify_panel()
        text: When the sander is ready, verify that it may be processed.
      - when: sanding_verified
        do: M32_cycle('220')
        text: When the panel is verified, sand it with grit 220.
      - when: sanding_done
        do: sanding_hold_open()
        text: When the sander is done, open sanding_hold.
      - when: at_spray
        do: M36_cycle('matt', 1)
        text: When LB40 sees the panel at the spray stop, spray it with a matt finish and in 1 coats.
      - when: spray_done
        do: spray_hold_open()
        text: When the sprayer is done, open spray_hold.
      - when: at_router
        do: M40_cycle(12)
        text: When LB41 sees the panel at the router stop, rout its groove 12 mm deep.
      - when: router_done
        do: router_hold_open()
        text: When the router is done, open router_hold.
      - when: at_moisture_test
        do: inspect_panel()
        text: When LB42 sees the panel at the moisture test stop, let the moisture meter check it.
      - when: check_ok
        do: moisture_test_hold_open()
        text: When the panel passes the moisture test, open moisture_test_hold.
      - when: on_outfeed
        do: start_outfeed_conveyor('forward', 7)
        text: When LB43 sees the panel on the outfeed, run outfeed_conveyor forward for 7 seconds.
planning_examples:
- order: process two panels of oak panel
  tasks:
  - module: panel_lane
    task: process one panel of 'oak panel'
  - module: panel_lane
    task: process one panel of 'oak panel'
agents:
  panel_lane_operator:
    role: operator
    module: panel_lane
    model: default
    history: 78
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
