# The 2-RRR of 2rrr.yaml with its link lengths as parameters: the spanning tree is the xacro
# file 2rrr.urdf.xacro, whose arguments l1, l2 (left leg A-E-C), l3 (the bar C-D), l4, l5
# (right leg B-F-D) and b (B's distance from A) [m] take their values from `args:` below,
# `--arg NAME=VALUE` on the command line or `pk.load("2rrr_param", args={...})`; the rest
# are the xacro file's defaults (those of 2rrr.yaml). The seed is the nominal design's:
# other lengths assemble from it in the same working mode where they can, and a design
# that cannot close its loop is an AssemblyError. Used by the design sweeps (README:
# "Design sweeps", examples/sweep_2rrr.yaml).
name: 2-RRR, parametric
urdf: 2rrr.urdf.xacro
args: {l1: 0.2, l4: 0.2}   # the defaults, written out: a sweep varies them
loops:
  - name: D
    type: point
    frames: [bar_end, fore_r_tip]
actuated: [A, E, B, F]
end_effector:
  frame: tool              # a link of the xacro file at the bar's middle (l3 / 2)
  task: [x, y, rz]
seed: {A: 0.67, E: 1.79, C: -2.47, B: 2.47, F: -1.79}
