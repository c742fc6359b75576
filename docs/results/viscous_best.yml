# Best viscous damper setting of 'python -m agents.passive_sweep' on laden_120_kx3ky3_low
# (score = mean of rms carbody lat. acc. and max leading-wheelset amplitude, each
# relative to the wagon without supplementary dampers; lower is better).
c_lateral: 60000.0
c_yaw: 200000.0
score: 0.9864
# c_lateral: N s/m per axlebox damper; c_yaw: N s/m per yaw damper
