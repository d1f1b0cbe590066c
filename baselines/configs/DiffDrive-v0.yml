# PPO hyperparameters for mobile_envs/DiffDrive-v0 (RL Zoo style; read by baselines.ppo.load_config).
# The policy acts in [-1, 1]^2, mapped to wheel speeds action_scale * a [rad/s]. The env allows +-60
# (3 m/s rim speed at r = 0.05 m); the seed circle needs ~20 rad/s (V = 1 m/s), and the seed start's
# pi/2 heading error asks for a fast turn in place: the full +-60 rad/s gives |V| <= 3 m/s and
# |omega| <= r 60 / l = 15 rad/s (l = 0.2 m), so the turn takes >= 0.1 s; a smaller scale would only
# slow it. (Before the 3 m/s limits the env allowed +-500 and the scale was +-300.) Exploration noise
# std exp(-2.2) x 60 = 6.6 rad/s at the start. env_kwargs is the training distribution; evaluation
# (best model) uses the seed circle with nominal parameters. randomize_model_error is left out: it
# changes only the controllers' nominal parameters, which PPO never reads (issue 10).
# Shipped agent: `train --env mobile_envs/DiffDrive-v0 --timesteps 1000000 --seed 0` (half of n_timesteps:
# the time budget of the 3 m/s retraining; best seed-circle evaluation at 901,120 steps).
mobile_envs/DiffDrive-v0:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: !!float 2e6
  normalize: {norm_obs: true, norm_reward: false}
  action_scale: [60.0, 60.0]          # right, left wheel speed half-ranges [rad/s]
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
  learning_rate: lin_3e-4          # linear decay to 0 (RL Zoo syntax)
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch: [64, 64]
    activation_fn: tanh
    log_std_init: -2.2
