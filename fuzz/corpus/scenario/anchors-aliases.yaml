controller:
  altitude: &pid {kp: 1, ki: 0, kd: 1}
  roll: *pid
  pitch: *pid
  yaw: *pid
