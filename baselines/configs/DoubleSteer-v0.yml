# PPO hyperparameters for mobile_envs/DoubleSteer-v0 (RL Zoo style; read by baselines.ppo.load_config).
# The policy acts in [-1, 1]^4, mapped to (front, rear wheel speed, front, rear steering rate)
# action_scale * a [rad/s]. The env allows +-30 (3 m/s rim speed at r = 0.1 m) and +-40 rad/s; at
# V = 1 m/s each wheel turns at ~10 rad/s: the full +-30 rad/s gives |V| <= 3 m/s (was +-40, 4 m/s,
# when the env allowed +-300); +-20 rad/s steering rate sweeps the +-1.4 rad range in 0.14 s, as the
# (1,1) config (two driven wheels for one mobility input: the kernel fits the motion to them by least
# squares). env_kwargs is the training distribution of the (2,0) and (1,1) configs.
# Shipped agent: NOT retrained with this scale: baselines/pretrained/ppo_double_steer.zip was trained
# with +-40 rad/s wheel speeds under the old limits (it never reached +-30 on the benchmark's seed
# circle or random scenarios). A run of this config (`train --env mobile_envs/DoubleSteer-v0 --seed 0`,
# 1,200,128 steps, 7 min under load) never tracked the seed circle (best reward 104, RMS ~1 m: lost),
# so it was not shipped; this robot needs a longer run or other hyperparameters under the new limits.
mobile_envs/DoubleSteer-v0:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: 1200000
  normalize: {norm_obs: true, norm_reward: false}
  action_scale: [30.0, 30.0, 20.0, 20.0]  # front, rear wheel speed, front, rear steering rate half-ranges [rad/s]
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
    log_std_init: -1.5
