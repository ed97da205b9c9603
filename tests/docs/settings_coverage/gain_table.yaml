# For the settings-table check (tests/docs/check_settings_tables.py): no example uses the
# gain_table controller, so this file makes the check reach its settings.
name: settings_coverage_gain_table
plant: {plugin: first_order}
loop: {dt: 0.1, controlled: [x]}
scenarios:
  step: {steps: 10, setpoints: {x: 1.0}}
controllers:
  scheduled:
    plugin: gain_table
    settings:
      schedule_on: {setpoint: x}
      breakpoints: [0, 1]
      loops:
        - measured: x
          input: u
          bounds: {kp: [0, 10], tau_i: [0.1, 10], tau_d: [0, 1]}
          table: {kp: [1, 2], tau_i: [1, 1], tau_d: [0, 0]}
