references:
  z:
    initial: 1
    changes:
      - {time: 1, value: 2, ramp: 0.5}
      - {time: 0.5, value: 3}
  yaw: {initial: 0, changes: []}
  force: 5
