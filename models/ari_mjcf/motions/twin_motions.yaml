# The ARI twin's own motions (our waypoints, in PAL's play_motion format), used when PAL's library
# is not at hand. Joint order and signs as the vendor's; positions [rad], times [s].
play_motion:
  motions:
    home:
      joints: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint, arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint, head_1_joint, head_2_joint]
      points:
        - time_from_start: 2.0
          positions: [-0.2005, 0.0494, 0.0385, 0.4014, -0.2007, 0.0491, 0.051, 0.402, 0.0, -0.0078]
      meta: {name: Home, usage: Position, description: The twin's home pose}
    greet:
      joints: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint, head_1_joint, head_2_joint]
      points:
        - time_from_start: 0.0
          positions: [-0.2007, 0.0491, 0.051, 0.402, 0.0, -0.0078]
        - time_from_start: 2.0
          positions: [-0.25, 1.5, 1.8, 0.6, -0.2, -0.1]
        - time_from_start: 2.8
          positions: [-0.25, 1.5, 1.8, 1.5, -0.2, -0.1]
        - time_from_start: 3.6
          positions: [-0.25, 1.5, 1.8, 0.6, -0.2, -0.1]
        - time_from_start: 4.4
          positions: [-0.25, 1.5, 1.8, 1.5, -0.2, -0.1]
        - time_from_start: 6.5
          positions: [-0.2007, 0.0491, 0.051, 0.402, 0.0, -0.0078]
      meta: {name: Greet, usage: Entertainment, description: Raise the right hand and wave}
    look_left_right:
      joints: [head_1_joint, head_2_joint]
      points:
        - time_from_start: 1.5
          positions: [0.8, 0.1]
        - time_from_start: 4.0
          positions: [-0.8, 0.1]
        - time_from_start: 5.5
          positions: [0.0, -0.0078]
      meta: {name: Look left and right, usage: Entertainment, description: Scan the room}
    nod_yes:
      joints: [head_1_joint, head_2_joint]
      points:
        - time_from_start: 0.4
          positions: [0.0, 0.2]
        - time_from_start: 0.8
          positions: [0.0, -0.1]
        - time_from_start: 1.2
          positions: [0.0, 0.2]
        - time_from_start: 1.8
          positions: [0.0, -0.0078]
      meta: {name: Nod, usage: Entertainment, description: Nod twice}
