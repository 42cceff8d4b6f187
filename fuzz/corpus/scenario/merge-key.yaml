base: &b {mass: 1}
vehicle:
  <<: *b
  arm_length: 0.2
