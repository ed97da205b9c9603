# examples/cstr_paper/setpoint_tracking.yaml with the CSTR exported as an FMI 2.0 Model Exchange FMU (built from
# cstr/cstr.c, shipped as lib/gainsched/fmus/cstr.fmu): only the plant differs.
include: ../cstr_paper/setpoint_tracking.yaml

plant:
  plugin: fmu
  settings:
    fmu: cstr.fmu        # a bare name not found beside this file: the shipped FMU
    disturbances: [Caf]  # an FMU input no controller manipulates
