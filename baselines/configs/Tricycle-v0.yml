# PPO hyperparameters for mobile_envs/Tricycle-v0 (RL Zoo style; read by baselines.ppo.load_config).
# The policy acts in [-1, 1]^2, mapped to (drive wheel speed, steering rate) action_scale * a [rad/s].
# The env allows +-30 (3 m/s rim speed at r = 0.1 m) and +-40 rad/s; the seed circle needs ~10 rad/s
# drive (V = 1 m/s) and beta ~ 0.2 rad. The full +-30 rad/s drive gives |V| <= 3 m/s (was +-40,
# |V| <= 4 m/s, when the env allowed +-300); +-20 rad/s steering rate sweeps the +-1.4 rad steering
# range in 0.14 s. env_kwargs is the training distribution; evaluation (best model) uses the seed
# circle with nominal parameters. randomize_model_error is left out: it changes only the
# controllers' nominal parameters, which PPO never reads (issue 10).
# Shipped agent: `train --env mobile_envs/Tricycle-v0 --timesteps 1000000 --seed 0 --out runs/tri`, then
# `train --resume runs/tri --timesteps 1600000` (the time budget of the 3 m/s retraining; it first tracked
# at 802,816 steps; best seed-circle evaluation at 1,601,536, the last).
mobile_envs/Tricycle-v0:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: !!float 2e6
  normalize: {norm_obs: true, norm_reward: false}
  action_scale: [30.0, 20.0]          # drive wheel speed, steering rate half-ranges [rad/s]
  env_kwargs:
    trajectory: random                # random circles (radius, speed, direction) and smooth curves
    episode_seconds: 10.0
    initial_error: [0.3, 1.8]         # start-pose offset half-widths [m, rad]
    previous_action: true             # the last command in the observation: the history a lagging, delayed plant needs
    randomize_plant:                  # the true plant, drawn per reset (mobile_envs/plant.py): size +-15 %,
      plant_scale: 0.15               # motor lag tau ~ U(0, 0.1) s, delay 0-2 periods, slip ~ U(0, 5 %)
      motor_time_constant: [0.0, 0.1]
      action_delay: [0, 2]
      wheel_slip: [0.0, 0.05]
  eval_freq: 100000
  eval_seconds: 20.0
  checkpoint_freq: 100000
  position_penalty: 0.5             # training reward r - 0.5 |h^d - O_m| - 0.5 |e_theta|
  heading_penalty: 0.5              # (dense shaping, training only; see baselines/sb3_vec_env.py)
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4          # linear decay to 0 (RL Zoo syntax): run 1 at a constant 3e-4 collapsed twice late in training
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch: [64, 64]
    activation_fn: tanh
    log_std_init: -1.5
