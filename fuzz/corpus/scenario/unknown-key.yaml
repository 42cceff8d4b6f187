duration: 1
vehicle:
  mas: 1
