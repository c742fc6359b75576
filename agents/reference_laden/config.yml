algo: ppo
preset: train_laden
n_envs: 64
timesteps: 1998848
round_to_rollout: false
seed: 0
env_kwargs: {}
resume: null
hyperparams: {}
config:
  policy: MlpPolicy
  n_envs: 64
  n_timesteps: 10000000
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
    gamma: 0.99
  env_kwargs:
    preset: train_random
  action_noise: null
  policy_kwargs:
    net_arch:
    - 128
    - 128
    log_std_init: -1.0
  frame_stack: null
  hyperparams:
    n_steps: 128
    batch_size: 2048
    n_epochs: 5
    gamma: 0.99
    gae_lambda: 0.95
    learning_rate: 0.0003
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    use_sde: false
