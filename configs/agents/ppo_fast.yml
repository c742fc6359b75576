# PPO configured for the native batched env on a 2-core machine (issue 26 item 1): the same
# rollout size as ppo.yml (8192 samples) from 4x the wagons (one numba call steps all 64,
# so the per-call Python cost is shared by 4x the samples; the policy forward pass too),
# and an update of 20 gradient steps of 2048 samples instead of 320 of 256 (the update
# took ~55 % of ppo.yml's wall time, profile in docs/results/training_throughput.md).
# Hidden layers 128 wide (a 4x cheaper forward/backward than 256); the learning rate is
# ppo.yml's. Measured, not tuned: agents.train_throughput compares both at equal env steps.
wagon_env/WagonDamping-v1:
  policy: MlpPolicy            # MLP actor-critic on the 30 sensor values
  n_envs: 64                   # wagons per vector step (one numba call)
  n_timesteps: 10000000        # env steps (10 ms each): issue 26's 10 M
  env_kwargs:                  # gymnasium.make keyword arguments (the env preset, configs/env)
    preset: train_random
  callback: agents.rollout_log.RolloutLogCallback  # reward terms + physics per rollout (rl_zoo3 only; agents.train adds it with --tensorboard)
  normalize:                   # VecNormalize, saved as vecnormalize.pkl
    norm_obs: true             # running mean/std of the observations
    norm_reward: true          # scale the returns (reward terms span 1e-3..100)
    clip_obs: 10.0             # clip normalised observations at +-10
  n_steps: 128                 # steps per env per rollout: 64 x 128 = 8192 samples (as ppo.yml), 1.28 s each
  batch_size: 2048             # minibatch size: 4 minibatches per epoch
  n_epochs: 5                  # passes over each rollout: 20 gradient steps per update
  gamma: 0.99                  # discount: horizon ~100 steps = 1 s (also the reward normaliser's)
  gae_lambda: 0.95             # GAE bias/variance trade-off
  learning_rate: 3.0e-4        # Adam step size (ppo.yml's)
  clip_range: 0.2              # PPO ratio clip
  ent_coef: 0.0                # no entropy bonus
  vf_coef: 0.5                 # value-loss weight
  max_grad_norm: 0.5           # gradient clip
  use_sde: false               # plain Gaussian exploration
  policy_kwargs:               # two hidden layers of 128; initial action std 0.37 (as ppo.yml)
    net_arch: [128, 128]
    log_std_init: -1.0
