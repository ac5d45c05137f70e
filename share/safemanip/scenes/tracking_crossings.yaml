# Tracking evaluation, crossings: people passing close to each other, the case where a
# position-only association swaps identities and the paper's feature term (per-sensor point
# densities, height) should not. Each pair differs in build (height, width).
# - In front of the robot (two lasers and both Kinects): anna walks north on x = 2.3, ben south
#   on x = 2.9; they pass each other 0.6 m apart, again and again.
# - Behind the robot (lasers only): carl walks north on x = -2.3, dora south on x = -2.8; they
#   pass 0.5 m apart.
# - Beside the robot (lasers only): eva walks along y = -2.4, finn across her lane on x = 0.5
#   about 0.6 s after her (an X crossing), both with the same period (2.9 s per leg).
# The robot (OmniRob + LWR4, two S300, two Kinects) stands at the origin facing +x.
#
# Tracked area: x and y in [-4, 4] m. Static map: walls and the shelf.
# Format: docs/scenes.md; the scenes are described in docs/tracking.md.
format: 1
name: tracking_crossings

objects:
  - {name: floor, kind: floor, shape: {box: [9, 9, 0.05]}, pose: {xyz: [0, 0, -0.025]}}
  - {name: wall_north, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, 4.6, 1.5]}}
  - {name: wall_south, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, -4.6, 1.5]}}
  - {name: wall_east, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [4.6, 0, 1.5]}}
  - {name: wall_west, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [-4.6, 0, 1.5]}}
  - {name: shelf, kind: shelf, shape: {box: [1.6, 0.4, 1.8]}, pose: {xyz: [0, 4.0, 0.9]}}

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
  - name: anna
    body: {height: 1.60, shoulder_width: 0.37, torso_radius: 0.14}
    start: [2.3, -2.4]
    start_yaw: 1.5707963267948966
    path:
      - {position: [2.3, 2.4], speed: 1.0, wait: 0.5}
      - {position: [2.3, -2.4], speed: 1.0, wait: 0.5}
    loop: true
  - name: ben
    body: {height: 1.92, shoulder_width: 0.47, torso_radius: 0.18}
    start: [2.9, 2.4]
    start_yaw: -1.5707963267948966
    path:
      - {position: [2.9, -2.4], speed: 1.0, wait: 0.5}
      - {position: [2.9, 2.4], speed: 1.0, wait: 0.5}
    loop: true
  - name: carl
    body: {height: 1.88, shoulder_width: 0.46}
    start: [-2.3, -2.0]
    start_yaw: 1.5707963267948966
    path:
      - {position: [-2.3, 2.0], speed: 1.2, wait: 0.5}
      - {position: [-2.3, -2.0], speed: 1.2, wait: 0.5}
    loop: true
  - name: dora
    body: {height: 1.62, shoulder_width: 0.38, torso_radius: 0.14, leg_radius: 0.06}
    start: [-2.8, 2.0]
    start_yaw: -1.5707963267948966
    path:
      - {position: [-2.8, -2.0], speed: 1.2, wait: 0.5}
      - {position: [-2.8, 2.0], speed: 1.2, wait: 0.5}
    loop: true
  - name: eva
    body: {height: 1.66, shoulder_width: 0.39}
    start: [-1.5, -2.4]
    path:
      - {position: [1.4, -2.4], speed: 1.0, wait: 1.0}
      - {position: [-1.5, -2.4], speed: 1.0, wait: 1.0}
    loop: true
  - name: finn
    body: {height: 1.85, shoulder_width: 0.45}
    start: [0.5, -4.0]
    start_yaw: 1.5707963267948966
    start_time: 0.9
    path:
      - {position: [0.5, -1.3], speed: 0.93, wait: 1.0}
      - {position: [0.5, -4.0], speed: 0.93, wait: 1.0}
    loop: true

trolleys: []
