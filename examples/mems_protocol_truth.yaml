format: plumb-calibration/1
generator: plumb 0.1.0 simulate --seed 1
accelerometer:
  model: seed9                # calibrated = T*S*(raw - bias), T unit lower-triangular
  input_units: counts           # units of the raw readings the parameters apply to
  output_units: g
  bias: [15, -85, 223]    # input units
  scale: [6.142578125e-05, 6.084594727e-05, 6.065063477e-05]    # S, output units per input unit
  nonorthogonality: [-0.0156, 0.0531, 0.0034]    # t_yx, t_zx, t_zy: T below the diagonal
  matrix: [[6.142578125e-05, 0, 0], [-9.582421875e-07, 6.084594727e-05, 0], [3.261708984e-06, 2.068762207e-07, 6.065063477e-05]]    # T*S: calibrated = matrix (raw - bias)
gyroscope:
  model: matrix               # calibrated = matrix*(raw - bias), in the accelerometer frame
  input_units: counts
  output_units: deg/s
  bias: [-427.5, 147.9, -80.7]    # input units
  matrix: [[0.00772519084, 3.053435115e-05, -8.396946565e-05], [-4.580152672e-05, 0.007564885496, 6.106870229e-05], [0.0001145038168, -2.290076336e-05, 0.007671755725]]    # output units per input unit
  decomposition: {misalignment_euler_zyx_deg: [-0.2293593065, -0.6289134413, -0.4535349621], nonorthogonality: [-0.001955883339, 0.003828862757, 0.00488832362], scale: [0.007726103737, 0.007564891398, 0.007672458287]}    # matrix = R(euler)*T*S
