# For the settings-table check (tests/docs/check_settings_tables.py): no example uses the
# open_loop controller, so this file makes the check reach its settings.
name: settings_coverage_open_loop
plant: {plugin: first_order}
loop: {dt: 0.1, controlled: [x]}
scenarios:
  step: {steps: 10, setpoints: {x: 1.0}}
controllers:
  replay:
    plugin: open_loop
    settings:
      inputs: {u: [0.5, 1.0, 1.0]}
