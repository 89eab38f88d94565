name: planar 4-RPR
description: >
  Four R-P-R legs from the corners of a 2 m square base to the corners of a 0.4 m square
  platform; the prismatic joints are the motors (forces [N]). At rz = 0 every leg points at
  the platform centre: an actuation singularity, the legs cannot hold a moment there.
urdf: rpr4.urdf
frames:
  - {name: centre, parent: platform, xyz: [-0.2, -0.2, 0]}
  - {name: corner1, parent: platform, xyz: [0.0, 0.0, 0]}
  - {name: corner2, parent: platform, xyz: [-0.4, 0.0, 0]}
  - {name: corner3, parent: platform, xyz: [-0.4, -0.4, 0]}
  - {name: corner4, parent: platform, xyz: [0.0, -0.4, 0]}
loops:
  - {name: L2, type: point, frames: [slider2, corner2]}
  - {name: L3, type: point, frames: [slider3, corner3]}
  - {name: L4, type: point, frames: [slider4, corner4]}
actuated: [P1, P2, P3, P4]
end_effector: {frame: centre, task: [x, y, rz]}
seed: {P1: 1.131370849898, P2: 1.131370849898, P3: 1.131370849898, P4: 1.131370849898}
