# SAC configured for the native batched env on a 2-core machine (issue 26 item 1): 64 wagons
# per vector step (one numba call, one policy forward pass for all 64) and 8 gradient steps
# per vector step, a replay ratio of 8 / 64 = 0.125 gradient steps per transition instead of
# sac.yml's 1 (sac.yml: 8 wagons x 8 gradient steps, ~24 env-steps/s here, the update ~all of
# the wall time). Hidden layers 128 wide (a 4x cheaper forward/backward than 256). Values not
# named here are sac.yml's. Measured, not tuned: agents.train_throughput compares both.
wagon_env/WagonDamping-v1:
  policy: MlpPolicy            # MLP actor and twin critics on the 30 sensor values
  n_envs: 64                   # wagons per vector step (one numba call)
  n_timesteps: 1000000         # env steps (10 ms each)
  env_kwargs:                  # gymnasium.make keyword arguments (the env preset, configs/env)
    preset: train_random
  callback: agents.rollout_log.RolloutLogCallback  # reward terms + physics per rollout (rl_zoo3 only; agents.train adds it with --tensorboard)
  normalize:                   # VecNormalize, saved as vecnormalize.pkl
    norm_obs: true             # running mean/std of the observations
    norm_reward: false         # off-policy: keep the raw reward scale in the buffer
    clip_obs: 10.0             # clip normalised observations at +-10
  learning_rate: 3.0e-4        # Adam step size (sac.yml's)
  buffer_size: 1000000         # replay buffer transitions (all of a 1 M budget)
  learning_starts: 4096        # random-action env steps before the first update: 64 vector steps (0.64 s per wagon)
  batch_size: 256              # minibatch size (sac.yml's)
  tau: 0.005                   # target-network Polyak factor
  gamma: 0.99                  # discount: horizon ~1 s
  train_freq: 1                # update every vector step (= 64 transitions)
  gradient_steps: 8            # gradient steps per vector step: 0.125 per transition
  ent_coef: auto               # learned entropy temperature
  policy_kwargs:               # two hidden layers of 128
    net_arch: [128, 128]
