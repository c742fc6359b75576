# RLlib PPO (new API stack) on the damping env, read by agents.rllib_train
# (wagon-env train --framework rllib). Each block is the keyword arguments of one PPOConfig
# method; an unknown key is an error. The values follow configs/agents/ppo.yml (SB3) where
# RLlib has the same setting. Starting points, not tuned.
timesteps: 2000000               # env steps (10 ms each): ~5.6 h of simulated running
env_kwargs:                      # the env's keyword arguments (env_config), the preset first
  preset: train_laden
env_runners:                     # PPOConfig.env_runners
  num_env_runners: 2             # env-runner actors (one CPU each, NUMBA_NUM_THREADS=1)
  num_envs_per_env_runner: 8     # wagons of the batched vector env in each runner
  rollout_fragment_length: auto  # steps per wagon per sample: train batch / (runners x wagons), 8192 / 16 = 512 (SB3: n_steps)
training:                        # PPOConfig.training
  train_batch_size_per_learner: 8192  # samples per iteration (SB3: n_envs x n_steps)
  minibatch_size: 256            # SGD minibatch
  num_epochs: 10                 # passes over each batch
  lr: 3.0e-4                     # Adam step size
  gamma: 0.99                    # discount: horizon ~100 steps = 1 s, two hunting periods
  lambda_: 0.95                  # GAE bias/variance trade-off
  clip_param: 0.2                # PPO ratio clip
  vf_clip_param: 1.0e+6          # no value-loss clip: returns are not normalised (SB3 scales them with VecNormalize, RLlib here does not)
  vf_loss_coeff: 0.5             # value-loss weight
  entropy_coeff: 0.0             # no entropy bonus
  grad_clip: 0.5                 # gradient-norm clip
model:                           # DefaultModelConfig of the RLModule
  fcnet_hiddens: [256, 256]      # two hidden layers of 256, as the SB3 policy
  fcnet_activation: tanh         # SB3's MlpPolicy default
  vf_share_layers: false         # separate value network, as SB3
