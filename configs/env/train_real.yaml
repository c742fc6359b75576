# Randomised training preset with the sim-to-real options drawn per episode (docs/model/env.md,
# Sim-to-real options): the conditions a policy must survive on a real wagon.
base: train_random
name: train_real
description: train_random plus sensor noise and bias, measurement latency, actuator bandwidth and rate limits, and actuator faults, drawn per episode.
realism:
  sensor_noise: [0.0, 2.0]          # x NOISE_STD (MEMS accelerometer 0.05 m/s^2, gyro 1e-3 rad/s, ...)
  sensor_bias: [0.0, 2.0]           # x BIAS_STD (mounting tilt 0.02 m/s^2, load-cell drift 50 N, ...)
  latency: [0.0, 0.02]              # s: anti-alias filter + fieldbus + one computation period
  actuator_bandwidth: [5.0, 20.0]   # Hz: hydraulic / electro-mechanical damper actuators
  actuator_rate_limit: [10.0, 50.0] # 1/s (F_max per s): full force reversal in 40-200 ms
  fault:
    probability: 0.2                # one episode in five has a failed actuator
    count: 1                        # a single actuator fails
    modes: [zero, stuck, passive]   # power loss, jammed valve, fail-safe passive orifice
    time: [2.0, 18.0]               # s after the start, inside the 20 s episode
