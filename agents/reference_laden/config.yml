algo: ppo
preset: train_laden
n_envs: 16
timesteps: 9000000
seed: 0
env_kwargs: {}
resume: null
config:
  policy: MlpPolicy
  n_envs: 16
  total_timesteps: 9000000
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
    gamma: 0.99
  hyperparams:
    n_steps: 256
    batch_size: 512
    n_epochs: 5
    gamma: 0.99
    gae_lambda: 0.95
    learning_rate: 0.0003
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    use_sde: false
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: -1.0
