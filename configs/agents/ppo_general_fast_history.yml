# ppo_general_fast.yml with an observation history (issue 26 item 3): the policy reads the
# last 4 normalised observations side by side (rl-zoo3's frame_stack, SB3's VecFrameStack
# after VecNormalize; agents.history rebuilds it in evaluation). With 0-20 ms of latency drawn
# per training episode, a single observation cannot tell how old the measurement is; four
# frames (40 ms) hold the last four commands beside the delayed responses to them.
wagon_env/WagonDamping-v1:
  policy: MlpPolicy            # MLP actor-critic on 4 x the 32 sensors_load values (30 sensors + 2 static wheelset loads)
  frame_stack: 4               # observation history: the last 4 control steps (40 ms), oldest first
  n_envs: 64                   # wagons per vector step (one numba call)
  n_timesteps: 1500032         # env steps (10 ms each, a multiple of n_envs): 4.2 h of simulated running, ~500 episodes of 30 s
  env_kwargs:                  # gymnasium.make keyword arguments (the env preset, configs/env)
    preset: train_general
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
