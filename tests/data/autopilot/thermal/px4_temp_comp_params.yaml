# Excerpt: the definitions of PX4's thermal compensation parameters for accelerometer 0 and
# gyroscope 0 and their enables (names, types and defaults only; descriptions shortened to
# PX4's own short lines). See SOURCE.md.
TC_A_ENABLE: {type: boolean, default: 0, short: "Thermal compensation for accelerometer sensors"}
TC_G_ENABLE: {type: boolean, default: 0, short: "Thermal compensation for rate gyro sensors"}
TC_A0_ID: {type: int32, default: 0, short: "ID of Accelerometer that the calibration is for"}
TC_A0_X3_0: {type: float, default: 0.0, short: "Accelerometer offset temperature ^3 polynomial coefficient - X axis"}
TC_A0_X3_1: {type: float, default: 0.0, short: "Accelerometer offset temperature ^3 polynomial coefficient - Y axis"}
TC_A0_X3_2: {type: float, default: 0.0, short: "Accelerometer offset temperature ^3 polynomial coefficient - Z axis"}
TC_A0_X2_0: {type: float, default: 0.0, short: "Accelerometer offset temperature ^2 polynomial coefficient - X axis"}
TC_A0_X2_1: {type: float, default: 0.0, short: "Accelerometer offset temperature ^2 polynomial coefficient - Y axis"}
TC_A0_X2_2: {type: float, default: 0.0, short: "Accelerometer offset temperature ^2 polynomial coefficient - Z axis"}
TC_A0_X1_0: {type: float, default: 0.0, short: "Accelerometer offset temperature ^1 polynomial coefficient - X axis"}
TC_A0_X1_1: {type: float, default: 0.0, short: "Accelerometer offset temperature ^1 polynomial coefficient - Y axis"}
TC_A0_X1_2: {type: float, default: 0.0, short: "Accelerometer offset temperature ^1 polynomial coefficient - Z axis"}
TC_A0_X0_0: {type: float, default: 0.0, short: "Accelerometer offset temperature ^0 polynomial coefficient - X axis"}
TC_A0_X0_1: {type: float, default: 0.0, short: "Accelerometer offset temperature ^0 polynomial coefficient - Y axis"}
TC_A0_X0_2: {type: float, default: 0.0, short: "Accelerometer offset temperature ^0 polynomial coefficient - Z axis"}
TC_A0_TREF: {type: float, default: 25.0, short: "Accelerometer calibration reference temperature"}
TC_A0_TMIN: {type: float, default: 0.0, short: "Accelerometer calibration minimum temperature"}
TC_A0_TMAX: {type: float, default: 100.0, short: "Accelerometer calibration maximum temperature"}
TC_G0_ID: {type: int32, default: 0, short: "ID of Gyro that the calibration is for"}
TC_G0_X3_0: {type: float, default: 0.0, short: "Gyro rate offset temperature ^3 polynomial coefficient - X axis"}
TC_G0_X3_1: {type: float, default: 0.0, short: "Gyro rate offset temperature ^3 polynomial coefficient - Y axis"}
TC_G0_X3_2: {type: float, default: 0.0, short: "Gyro rate offset temperature ^3 polynomial coefficient - Z axis"}
TC_G0_X2_0: {type: float, default: 0.0, short: "Gyro rate offset temperature ^2 polynomial coefficient - X axis"}
TC_G0_X2_1: {type: float, default: 0.0, short: "Gyro rate offset temperature ^2 polynomial coefficient - Y axis"}
TC_G0_X2_2: {type: float, default: 0.0, short: "Gyro rate offset temperature ^2 polynomial coefficient - Z axis"}
TC_G0_X1_0: {type: float, default: 0.0, short: "Gyro rate offset temperature ^1 polynomial coefficient - X axis"}
TC_G0_X1_1: {type: float, default: 0.0, short: "Gyro rate offset temperature ^1 polynomial coefficient - Y axis"}
TC_G0_X1_2: {type: float, default: 0.0, short: "Gyro rate offset temperature ^1 polynomial coefficient - Z axis"}
TC_G0_X0_0: {type: float, default: 0.0, short: "Gyro rate offset temperature ^0 polynomial coefficient - X axis"}
TC_G0_X0_1: {type: float, default: 0.0, short: "Gyro rate offset temperature ^0 polynomial coefficient - Y axis"}
TC_G0_X0_2: {type: float, default: 0.0, short: "Gyro rate offset temperature ^0 polynomial coefficient - Z axis"}
TC_G0_TREF: {type: float, default: 25.0, short: "Gyro calibration reference temperature"}
TC_G0_TMIN: {type: float, default: 0.0, short: "Gyro calibration minimum temperature"}
TC_G0_TMAX: {type: float, default: 100.0, short: "Gyro calibration maximum temperature"}
