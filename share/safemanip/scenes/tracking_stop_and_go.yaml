# Tracking evaluation, stop-and-go: people who walk, stop for 1 s to 3 s and walk on (the test of
# the moving / static classification and of the prediction when a person starts or stops), a
# trolley that is parked and pushed on, and a robot that drives too: the evaluation program moves
# the base back and forth along x (0.3 m/s for 3 s, stop 2 s, back, stop), so the tracker must
# place its tracks in the world through the base odometry, which drifts (1 %).
# The robot (OmniRob + LWR4, two S300, two Kinects) starts at the origin facing +x.
#
# Tracked area: x and y in [-4, 4] m. Static map: walls and the shelf.
# Format: docs/scenes.md; the scenes are described in docs/tracking.md.
format: 1
name: tracking_stop_and_go

objects:
  - {name: floor, kind: floor, shape: {box: [9, 9, 0.05]}, pose: {xyz: [0, 0, -0.025]}}
  - {name: wall_north, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, 4.6, 1.5]}}
  - {name: wall_south, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, -4.6, 1.5]}}
  - {name: wall_east, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [4.6, 0, 1.5]}}
  - {name: wall_west, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [-4.6, 0, 1.5]}}
  - {name: shelf, kind: shelf, shape: {box: [1.6, 0.4, 1.8]}, pose: {xyz: [1.0, 4.2, 0.9]}}

robot:
  model_file: share:robots/omnirob_lwr4.urdf
  start: {lwr_joint_2: -0.5, lwr_joint_4: 1.2, lwr_joint_6: -0.8}
  odometry_drift_translation: 0.01
  odometry_drift_rotation: 0.01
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
  # South lane with three stops.
  - name: jan
    start: [-3.2, -2.4]
    path:
      - {position: [-1.2, -2.4], speed: 1.2, wait: 2.0}
      - {position: [0.8, -2.4], speed: 1.2, wait: 1.5}
      - {position: [3.2, -2.4], speed: 1.2, wait: 2.0}
      - {position: [0.0, -2.4], speed: 1.4, wait: 1.0}
      - {position: [-3.2, -2.4], speed: 1.4, wait: 1.0}
    loop: true
  # In front of the robot (Kinects' view): north with a long stop in the middle.
  - name: kim
    body: {height: 1.68, shoulder_width: 0.40}
    start: [3.0, -2.0]
    start_yaw: 1.5707963267948966
    path:
      - {position: [3.0, 0.0], speed: 0.9, wait: 3.0}
      - {position: [3.0, 2.0], speed: 0.9, wait: 1.0}
      - {position: [3.0, -2.0], speed: 1.1, wait: 2.0}
    loop: true
  # North lane, fast, with short stops.
  - name: lea
    body: {height: 1.80, shoulder_width: 0.44}
    start: [2.4, 2.8]
    start_yaw: 3.141592653589793
    start_time: 0.5
    path:
      - {position: [0.4, 2.8], speed: 1.5, wait: 1.0}
      - {position: [-1.6, 2.8], speed: 1.5, wait: 1.0}
      - {position: [-3.2, 2.8], speed: 1.5, wait: 1.5}
      - {position: [2.4, 2.8], speed: 1.5, wait: 1.0}
    loop: true

trolleys:
  # Behind the robot: parked for 3 s at each end.
  - name: trolley
    start: [-2.4, 1.2]
    path:
      - {position: [-2.4, -1.0], speed: 0.6, wait: 3.0}
      - {position: [-2.4, 1.2], speed: 0.6, wait: 3.0}
    loop: true
