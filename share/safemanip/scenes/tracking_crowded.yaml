# Tracking evaluation, crowded: eleven people and two trolleys moving at once, and two people
# standing (fifteen bodies). People walk four rectangular circuits, several per circuit at the
# same speed (so they keep their spacing) and start at different corners; on each circuit the two
# long sides are 0.8 m apart, so people on opposite sides pass each other at 0.8 m. Two trolleys
# are pushed back and forth beside the robot; one worker stands at the workbench behind the robot,
# another in front of it. The robot (OmniRob + LWR4, two S300, two Kinects) stands at the origin
# facing +x.
#
# Tracked area: x and y in [-4, 4] m. Static map: walls, the shelf and the workbench.
# Format: docs/scenes.md; the scenes are described in docs/tracking.md.
format: 1
name: tracking_crowded

objects:
  - {name: floor, kind: floor, shape: {box: [9, 9, 0.05]}, pose: {xyz: [0, 0, -0.025]}}
  - {name: wall_north, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, 4.6, 1.5]}}
  - {name: wall_south, kind: wall, shape: {box: [9.4, 0.2, 3]}, pose: {xyz: [0, -4.6, 1.5]}}
  - {name: wall_east, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [4.6, 0, 1.5]}}
  - {name: wall_west, kind: wall, shape: {box: [0.2, 9, 3]}, pose: {xyz: [-4.6, 0, 1.5]}}
  - {name: shelf, kind: shelf, shape: {box: [1.6, 0.4, 1.8]}, pose: {xyz: [0, 4.2, 0.9]}}
  - {name: workbench, kind: workbench, shape: {box: [0.6, 1.2, 0.05]}, pose: {xyz: [-1.7, 0, 0.875]}}
  - {name: workbench_leg_1, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-1.45, 0.55, 0.425]}}
  - {name: workbench_leg_2, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-1.45, -0.55, 0.425]}}
  - {name: workbench_leg_3, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-1.95, 0.55, 0.425]}}
  - {name: workbench_leg_4, kind: workbench, shape: {box: [0.05, 0.05, 0.85]}, pose: {xyz: [-1.95, -0.55, 0.425]}}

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
  # South circuit: x in [-3.4, 3.4], y in {-3.3, -2.5}, 1.2 m/s, three people.
  - name: s1
    start: [-3.4, -3.3]
    path:
      - {position: [3.4, -3.3], speed: 1.2}
      - {position: [3.4, -2.5], speed: 1.2}
      - {position: [-3.4, -2.5], speed: 1.2}
      - {position: [-3.4, -3.3], speed: 1.2}
    loop: true
  - name: s2
    body: {height: 1.68, shoulder_width: 0.40}
    start: [3.4, -2.5]
    start_yaw: 3.141592653589793
    path:
      - {position: [-3.4, -2.5], speed: 1.2}
      - {position: [-3.4, -3.3], speed: 1.2}
      - {position: [3.4, -3.3], speed: 1.2}
      - {position: [3.4, -2.5], speed: 1.2}
    loop: true
  - name: s3
    body: {height: 1.90, shoulder_width: 0.46}
    start: [0.0, -3.3]
    path:
      - {position: [3.4, -3.3], speed: 1.2}
      - {position: [3.4, -2.5], speed: 1.2}
      - {position: [-3.4, -2.5], speed: 1.2}
      - {position: [-3.4, -3.3], speed: 1.2}
      - {position: [0.0, -3.3], speed: 1.2}
    loop: true
  # North circuit: x in [-3.4, 3.4], y in {2.5, 3.3}, 1.0 m/s, three people.
  - name: n1
    body: {height: 1.60, shoulder_width: 0.37, torso_radius: 0.14}
    start: [3.4, 3.3]
    start_yaw: 3.141592653589793
    path:
      - {position: [-3.4, 3.3], speed: 1.0}
      - {position: [-3.4, 2.5], speed: 1.0}
      - {position: [3.4, 2.5], speed: 1.0}
      - {position: [3.4, 3.3], speed: 1.0}
    loop: true
  - name: n2
    start: [-3.4, 2.5]
    path:
      - {position: [3.4, 2.5], speed: 1.0}
      - {position: [3.4, 3.3], speed: 1.0}
      - {position: [-3.4, 3.3], speed: 1.0}
      - {position: [-3.4, 2.5], speed: 1.0}
    loop: true
  - name: n3
    body: {height: 1.80}
    start: [0.0, 3.3]
    start_yaw: 3.141592653589793
    path:
      - {position: [-3.4, 3.3], speed: 1.0}
      - {position: [-3.4, 2.5], speed: 1.0}
      - {position: [3.4, 2.5], speed: 1.0}
      - {position: [3.4, 3.3], speed: 1.0}
      - {position: [0.0, 3.3], speed: 1.0}
    loop: true
  # West circuit: x in {-3.4, -2.6}, y in [-1.5, 1.5], 0.9 m/s, two people.
  - name: w1
    start: [-3.4, -1.5]
    start_yaw: 1.5707963267948966
    path:
      - {position: [-3.4, 1.5], speed: 0.9}
      - {position: [-2.6, 1.5], speed: 0.9}
      - {position: [-2.6, -1.5], speed: 0.9}
      - {position: [-3.4, -1.5], speed: 0.9}
    loop: true
  - name: w2
    body: {height: 1.70, shoulder_width: 0.40}
    start: [-2.6, 1.5]
    start_yaw: -1.5707963267948966
    path:
      - {position: [-2.6, -1.5], speed: 0.9}
      - {position: [-3.4, -1.5], speed: 0.9}
      - {position: [-3.4, 1.5], speed: 0.9}
      - {position: [-2.6, 1.5], speed: 0.9}
    loop: true
  # East circuit, in front of the robot (seen by the Kinects): x in {2.6, 3.4}, y in [-1.5, 1.5].
  - name: e1
    body: {height: 1.84, shoulder_width: 0.45}
    start: [2.6, -1.5]
    start_yaw: 1.5707963267948966
    path:
      - {position: [2.6, 1.5], speed: 0.9}
      - {position: [3.4, 1.5], speed: 0.9}
      - {position: [3.4, -1.5], speed: 0.9}
      - {position: [2.6, -1.5], speed: 0.9}
    loop: true
  - name: e2
    body: {height: 1.65, shoulder_width: 0.39}
    start: [3.4, 1.5]
    start_yaw: -1.5707963267948966
    path:
      - {position: [3.4, -1.5], speed: 0.9}
      - {position: [2.6, -1.5], speed: 0.9}
      - {position: [2.6, 1.5], speed: 0.9}
      - {position: [3.4, 1.5], speed: 0.9}
    loop: true
  # A third walker on the east circuit.
  - name: e3
    start: [3.4, -0.2]
    start_yaw: -1.5707963267948966
    path:
      - {position: [3.4, -1.5], speed: 0.9}
      - {position: [2.6, -1.5], speed: 0.9}
      - {position: [2.6, 1.5], speed: 0.9}
      - {position: [3.4, 1.5], speed: 0.9}
      - {position: [3.4, -0.2], speed: 0.9}
    loop: true
  # Standing workers: at the workbench behind the robot, and in front of the robot's right side.
  - {name: worker_bench, start: [-1.7, -1.0], start_yaw: 1.5707963267948966}
  - {name: worker_front, body: {height: 1.72}, start: [1.9, -0.7], start_yaw: 3.141592653589793}

trolleys:
  # Pushed back and forth on both sides of the robot, 1.65 m from its centre line.
  - name: trolley_south
    start: [-1.0, -1.65]
    path:
      - {position: [1.4, -1.65], speed: 0.7, wait: 1.0}
      - {position: [-1.0, -1.65], speed: 0.7, wait: 1.0}
    loop: true
  - name: trolley_north
    size: [0.7, 0.45, 1.0]
    start: [1.4, 1.65]
    path:
      - {position: [-1.0, 1.65], speed: 0.8, wait: 0.5}
      - {position: [1.4, 1.65], speed: 0.8, wait: 0.5}
    loop: true
