# Tracking evaluation, nominal: four people walking their own lanes around the standing robot,
# none passing closer than 0.8 m to another. The robot (OmniRob + LWR4, the paper's two SICK S300
# and two Kinects) stands at the origin facing +x; the lasers see the whole room at 5 cm above the
# floor, the Kinects the area in front of it (about x = 1 m to 3.6 m, |y| up to 2.2 m).
#
# Tracked area: x and y in [-4, 4] m (the room's inner faces are at +-4.5 m). The shelf and the
# workbench inside it are static objects: they belong to the static map. The evaluation program
# (benchmarks/tracking/eval_tracking) varies sensor seeds, start times and start positions per
# seed. Format: docs/scenes.md; the scenes are described in docs/tracking.md.
format: 1
name: tracking_nominal

objects:
  - {name: floor, kind: floor, shape: {box: [9, 9, 0.05]}, pose: {xyz: [0, 0, -0.025]}}
  - {name: wall_north, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, 4.6, 1.5]}}
  - {name: wall_south, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, -4.6, 1.5]}}
  - {name: wall_east, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [4.6, 0, 1.5]}}
  - {name: wall_west, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [-4.6, 0, 1.5]}}
  - {name: shelf, kind: shelf, shape: {box: [0.4, 1.6, 1.8]}, pose: {xyz: [-3.7, 0, 0.9]}}
  # A workbench: a 1.2 m x 0.6 m top 0.9 m above the floor on four legs.
  - {name: workbench, kind: workbench, shape: {box: [1.2, 0.6, 0.05]}, pose: {xyz: [-1.5, 1.8, 0.875]}}
  - {name: workbench_leg_1, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-2.05, 1.55, 0.425]}}
  - {name: workbench_leg_2, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-2.05, 2.05, 0.425]}}
  - {name: workbench_leg_3, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-0.95, 1.55, 0.425]}}
  - {name: workbench_leg_4, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-0.95, 2.05, 0.425]}}

robot:
  model_file: share:robots/omnirob_lwr4.urdf
  start: {lwr_joint_2: -0.5, lwr_joint_4: 1.2, lwr_joint_6: -0.8}
  seed: 1

# The S300 scan 0.15 m above the floor here (0.1 m above their links at 0.05 m): the simulated
# people walk with straight legs swinging about the hips, which lifts both feet up to about 0.09 m
# mid-stride, so a plane at 0.05 m would lose every walking person about half of the time.
sensors:
  - {id: laser_front, type: laser, preset: s300, mount: {link: laser_front, pose: {xyz: [0, 0, 0.1]}}, seed: 1}
  - {id: laser_rear, type: laser, preset: s300, mount: {link: laser_rear, pose: {xyz: [0, 0, 0.1]}}, phase: 0.02, seed: 2}
  - {id: kinect_left, type: depth_camera, preset: kinect, mount: {link: kinect_left}, seed: 3}
  - {id: kinect_right, type: depth_camera, preset: kinect, mount: {link: kinect_right}, phase: 0.0167, seed: 4}

people:
  # South lane, back and forth across the room behind and beside the robot.
  - name: alice
    start: [-3.2, -2.8]
    path:
      - {position: [3.2, -2.8], speed: 1.2, wait: 1.0}
      - {position: [-3.2, -2.8], speed: 1.2, wait: 1.0}
    loop: true
  # East lane, through the Kinects' view in front of the robot.
  - name: bob
    body: {height: 1.86, shoulder_width: 0.46}
    start: [2.6, -1.8]
    start_yaw: 1.5707963267948966
    path:
      - {position: [2.6, 3.2], speed: 1.0, wait: 0.5}
      - {position: [2.6, -1.8], speed: 1.0, wait: 0.5}
    loop: true
  # North lane, slowly, behind the workbench.
  - name: carol
    body: {height: 1.62, shoulder_width: 0.38, torso_radius: 0.14}
    start: [1.8, 3.0]
    start_yaw: 3.141592653589793
    path:
      - {position: [-3.0, 3.0], speed: 0.8, wait: 1.0}
      - {position: [1.8, 3.0], speed: 0.8, wait: 1.0}
    loop: true
  # West lane, fast, between the shelf and the workbench.
  - name: dave
    start: [-2.8, -1.8]
    start_yaw: 1.5707963267948966
    start_time: 1.0
    path:
      - {position: [-2.8, 1.2], speed: 1.4, wait: 0.5}
      - {position: [-2.8, -1.8], speed: 1.4, wait: 0.5}
    loop: true

trolleys: []
