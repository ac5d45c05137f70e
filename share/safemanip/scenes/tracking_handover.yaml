# Tracking evaluation, sensor handover: two people walking from the laser-only space behind and
# beside the robot into the space in front of it that the Kinects also see, waiting there side by
# side 0.7 m apart, and walking back. On entering the Kinects' view a hypothesis gains a sensor,
# a height and a different centroid (the lasers see the legs, the cameras the whole body); on
# leaving, it loses them. Both cross that boundary close to each other, hugo 1.5 s after gina.
# A third person (ivo) walks along the boundary of the Kinects' view on the robot's left.
# The robot (OmniRob + LWR4, two S300, two Kinects) stands at the origin facing +x.
#
# Tracked area: x and y in [-4, 4] m. Static map: walls and the workbench behind the robot.
# Format: docs/scenes.md; the scenes are described in docs/tracking.md.
format: 1
name: tracking_handover

objects:
  - {name: floor, kind: floor, shape: {box: [9, 9, 0.05]}, pose: {xyz: [0, 0, -0.025]}}
  - {name: wall_north, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, 4.6, 1.5]}}
  - {name: wall_south, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, -4.6, 1.5]}}
  - {name: wall_east, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [4.6, 0, 1.5]}}
  - {name: wall_west, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [-4.6, 0, 1.5]}}
  - {name: workbench, kind: workbench, shape: {box: [0.6, 1.2, 0.05]}, pose: {xyz: [-3.2, 0, 0.875]}}
  - {name: workbench_leg_1, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-2.95, 0.55, 0.425]}}
  - {name: workbench_leg_2, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-2.95, -0.55, 0.425]}}
  - {name: workbench_leg_3, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-3.45, 0.55, 0.425]}}
  - {name: workbench_leg_4, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-3.45, -0.55, 0.425]}}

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
  - name: gina
    body: {height: 1.62, shoulder_width: 0.38, torso_radius: 0.14}
    start: [-1.8, -2.6]
    start_yaw: 0.47
    path:
      - {position: [2.6, -0.35], speed: 1.0, wait: 1.5}
      - {position: [-1.8, -2.6], speed: 1.0, wait: 1.0}
    loop: true
  - name: hugo
    body: {height: 1.90, shoulder_width: 0.46, torso_radius: 0.17}
    start: [-1.8, 2.6]
    start_yaw: -0.47
    start_time: 1.5
    path:
      - {position: [2.6, 0.35], speed: 1.0, wait: 1.5}
      - {position: [-1.8, 2.6], speed: 1.0, wait: 1.0}
    loop: true
  - name: ivo
    start: [0.8, 3.4]
    start_yaw: 0.0
    start_time: 3.0
    path:
      - {position: [3.6, 3.4], speed: 0.9, wait: 1.0}
      - {position: [3.6, 1.6], speed: 0.9, wait: 1.0}
      - {position: [0.8, 3.4], speed: 0.9, wait: 1.0}
    loop: true

trolleys: []
