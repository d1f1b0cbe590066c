# PPO hyperparameters for mobile_envs/SteerCastor-v0 (RL Zoo style; read by baselines.ppo.load_config).
# The policy acts in [-1, 1]^4, mapped to (steerable wheel speed, right and left castor wheel speeds,
# steering rate) action_scale * a [rad/s]. The env allows +-120 (3 m/s rim speed on the r = 0.025 m
# castor wheels) and +-40 rad/s. The robot is over-actuated (three driven wheels for two mobility
# inputs; the kernel fits the motion to them by least squares), so the scales follow the wheels'
# radii: at V = 1 m/s the steerable wheel (r = 0.1 m) turns at 10 rad/s and the castor wheels at
# ~40 rad/s; +-40 and +-100 rad/s give |V| <= 4 and 2.5 m/s (the random references reach about
# 2.3 m/s), within the 3 m/s limits (the scales were chosen when the env allowed +-300). +-20 rad/s steering rate sweeps
# the +-1.4 rad range in 0.14 s, as the (1,1) config. A first run with +-160 rad/s castor scales and
# log_std_init -1.5 (castor noise std 35 rad/s at the start; the castor rows dominate the least-squares
# fit) tracked worse on every scenario checked (README, "PPO against the analytic laws").
# n_timesteps fits the 10-minute wall-time budget on the 2-core development machine (README).
# env_kwargs is the training distribution of the (2,0) and (1,1) configs.
# Shipped agent: NOT yet retrained under the 3 m/s limits (no time); its scales fit them, but it loses
# the seed circle under them (1.04 m, terminated at 2.1 s), as the Lyapunov law does.
mobile_envs/SteerCastor-v0:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: 1600000
  normalize: {norm_obs: true, norm_reward: false}
  action_scale: [40.0, 100.0, 100.0, 20.0]  # steerable, right castor, left castor wheel speed, steering rate half-ranges [rad/s]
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
  learning_rate: lin_3e-4          # linear decay to 0 (RL Zoo syntax), as the (2,0) and (1,1) configs
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch: [64, 64]
    activation_fn: tanh
    log_std_init: -2.0
