algo: recurrentppo
preset: train_general_smooth
n_envs: 64
timesteps: 999936
round_to_rollout: false
seed: 60
env_kwargs: {}
resume: /work/runs/stage3/s0/checkpoints/rl_model_2999808_steps.zip
hyperparams:
  learning_rate: 5.0e-05
config:
  policy: MlpLstmPolicy
  n_envs: 64
  n_timesteps: 1500032
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
    gamma: 0.99
  env_kwargs:
    preset: train_general
  action_noise: null
  policy_kwargs:
    lstm_hidden_size: 64
    enable_critic_lstm: false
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
