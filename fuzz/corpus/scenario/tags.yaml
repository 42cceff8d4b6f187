duration: !!float 1
vehicle: !!map {mass: !!str 1}
name: !custom x
