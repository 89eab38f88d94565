# The bundled 2-RRR standing in a vertical plane: the same URDF (aluminium rods of 8 mm
# diameter, 27 g per 0.2 m link), gravity along -y, in the plane of the mechanism, so that
# the links' weights load the motors (with the default gravity along -z they do not).
name: vertical 2-RRR
urdf: ../../urdf/2rrr.urdf
loops:
  - {name: D, type: point, frames: [bar_end, fore_r_tip]}
actuated: [A, E, B, F]
end_effector: {frame: tool, task: [x, y, rz]}
seed: {A: 0.67, E: 1.79, C: -2.47, B: 2.47, F: -1.79}
frames:
  - {name: tool, parent: bar, xyz: [0.075, 0, 0]}
gravity: [0.0, -9.81, 0.0]   # [m/s^2], world axes
