# A design sweep of the parametric 2-RRR (urdf/2rrr_param.yaml): the two arm lengths l1 (A-E)
# and l4 (B-F) over every combination of the values below, each design tracking the same
# circle about the nominal seed pose under the paper's load, with minimum-norm and min-max
# torques. Run it with `pkmtorque sweep examples/sweep_2rrr.yaml` (README: "Design sweeps").
name: 2-RRR arm lengths
mechanism: ../urdf/2rrr_param.yaml
parameters:
  l1: [0.18, 0.2, 0.22]      # [m]
  l4: [0.18, 0.2]            # [m]
path:
  circle: [0.075, 0.25, 0.02]   # centre x, y [m], radius [m]
  samples: 120
  hold: {rz: 0.0}               # the bar stays horizontal [rad]
wrench: [-1.0, -1.0, 0.0]       # fx [N], fy [N], mz [N·m]
methods: [minnorm, minmax]
