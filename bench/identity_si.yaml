# The identity calibration in m/s^2 and rad/s: what the read and track benchmarks apply to turn
# a log into a CSV of the same samples, or track it with nothing corrected.
format: plumb-calibration/1
generator: bench/identity_si.yaml
accelerometer:
  model: linear
  input_units: m/s^2
  output_units: m/s^2
  bias: [0, 0, 0]
  scale: [1, 1, 1]
  nonorthogonality: [0, 0, 0]
gyroscope:
  model: matrix
  input_units: rad/s
  output_units: rad/s
  bias: [0, 0, 0]
  matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
