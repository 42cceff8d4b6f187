gravity: .nan
duration: .inf
vehicle: {mass: -.inf}
