# PPO hyperparameters for mobile_envs/Omni-v0 (RL Zoo style; read by baselines.ppo.load_config).
# The policy acts in [-1, 1]^3, mapped to the three omniwheels' speeds action_scale * a [rad/s].
# The env allows +-60 rad/s (3 m/s rim speed at r = 0.05 m); the seed circle needs ~20 rad/s
# (V = 1 m/s), and the robot turns and translates independently, so the seed start's heading error
# needs no turn before moving. The full +-60 rad/s gives |V| from 3 m/s (towards a wheel's axis) to
# 3.46 m/s (between two), and |omega| <= r 60 / l = 15 rad/s (l = 0.2 m) (was +-100 rad/s, |V| 5 to
# 5.8 m/s, when the env allowed +-300). Exploration noise std exp(-2.2) x 60 = 6.6 rad/s at the start.
# env_kwargs is the training distribution of the (2,0) and (1,1) configs; evaluation (best model)
# uses the nominal seed circle.
# Shipped agent: `train --env mobile_envs/Omni-v0 --timesteps 500000 --seed 0 --out runs/omni`, resumed
# with `train --resume runs/omni --timesteps 1000000`, then `--timesteps 1600000` (the time budget of the
# 3 m/s retraining; it first tracked at 602,112 steps; best seed-circle evaluation at 1,503,232).
mobile_envs/Omni-v0:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: 1000000
  normalize: {norm_obs: true, norm_reward: false}
  action_scale: [60.0, 60.0, 60.0]    # wheel speed half-ranges of the three omniwheels [rad/s]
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
    log_std_init: -2.2
