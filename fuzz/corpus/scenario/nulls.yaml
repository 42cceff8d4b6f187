duration: ~
vehicle:
  rotor: {thrust_min: null, thrust_max: ~, time_constant: }
