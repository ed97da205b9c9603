# The paper's static PID (examples/cstr_paper/static_pid.yaml) on the CSTR exported as an FMU:
# everything comes from the native experiment but the plant, which is the FMI 2.0 Model Exchange
# FMU built from cstr/cstr.c (shipped as lib/gainsched/fmus/cstr.fmu). Same total cost:
#   gainsched simulate examples/fmu_plant/static_pid.yaml --noise off
include: ../cstr_paper/static_pid.yaml

plant:
  plugin: fmu
  settings:
    fmu: cstr.fmu        # a bare name not found beside this file: the shipped FMU
    disturbances: [Caf]  # an FMU input no controller manipulates
