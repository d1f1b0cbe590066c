# Tuned gains of the analytic laws, one entry per robot and law, written by
# `mobile-envs tune ... --gains-file agents/tuned_gains.yml` (baselines/tune.py); read by
# agents.make_controller(name, env, gains="tuned"). `held_out` compares the tuned and the report's
# gains on episodes the study never saw; `command` is the run that made the entry; `training.action_high`
# the actuator limits it ran under (entries without it predate that field).
diff_drive:
  hybrid:
    gains: {kp: 376.3, kd: 41.43, static_kp: 61.27, d: 0.06015, switch_fraction: 0.1427}
    report_gains: {kp: 20.0, kd: 10.0, static_kp: 10.0, d: 0.15, switch_fraction: 0.5}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        randomize_model_error: 0.1
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 20
      pruning_prefix_steps: 250
      sub_env_steps: 5120000
      sampler: TPE, seed 0
      best_trial: 80
      best_value: 0.0110811
      report_value: 0.0397842
      wall_time_s: 32.7
      new_trials: 25
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0111693, rms_report: 0.0377836, worst_half_tuned: 0.0138378,
      worst_half_report: 0.0435627}
    command: mobile-envs tune --controller hybrid --env mobile_envs/DiffDrive-v0 --trials 80 --out runs/tune/DiffDrive-hybrid
      --gains-file agents/tuned_gains.yml
  dynamic:
    gains: {kp: 24.77, kd: 8.173}
    report_gains: {kp: 20.0, kd: 10.0}
    objective: mean RMS position error of O_m [m], a wrong-way episode counted as 2 m (baselines/direction.py)
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        previous_action: true
        randomize_plant:
          plant_scale: 0.15
          motor_time_constant: [0.0, 0.1]
          action_delay: [0, 2]
          wheel_slip: [0.0, 0.05]
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 40
      pruning_prefix_steps: 250
      sub_env_steps: 3840000
      sampler: TPE, seed 0
      best_trial: 42
      best_value: 0.053411
      report_value: 0.0858506
      action_high: [60.0, 60.0]
      wall_time_s: 111.5
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0684464, rms_report: 0.0723072, worst_half_tuned: 0.106546,
      worst_half_report: 0.112208, wrong_way_tuned: 1, wrong_way_report: 0}
    command: mobile-envs tune --controller dynamic --env mobile_envs/DiffDrive-v0 --trials 80 --out runs/tune/DiffDrive-dynamic
      --gains-file agents/tuned_gains.yml
  lyapunov:
    gains: {kx: 29.51, ky: 277.4, ktheta: 7.456}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        randomize_model_error: 0.1
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 16
      pruning_prefix_steps: 250
      sub_env_steps: 5376000
      sampler: TPE, seed 0
      best_trial: 44
      best_value: 0.0135848
      report_value: 0.0718222
      wall_time_s: 98.9
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0134012, rms_report: 0.0842319, worst_half_tuned: 0.0168145,
      worst_half_report: 0.120413}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/DiffDrive-v0 --trials 80 --out runs/tune/DiffDrive-lyapunov
      --gains-file agents/tuned_gains.yml
  static:
    gains: {kp: 6.28, d: 0.01394}
    report_gains: {kp: 10.0, d: 0.15}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        randomize_model_error: 0.1
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 28
      pruning_prefix_steps: 250
      sub_env_steps: 4608000
      sampler: TPE, seed 0
      best_trial: 40
      best_value: 0.0262975
      report_value: 0.151355
      wall_time_s: 110.2
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.025933, rms_report: 0.151282, worst_half_tuned: 0.0307833,
      worst_half_report: 0.154738}
    command: mobile-envs tune --controller static --env mobile_envs/DiffDrive-v0 --trials 80 --out runs/tune/DiffDrive-static
      --gains-file agents/tuned_gains.yml
tricycle:
  hybrid:
    gains: {kp: 365.8, kd: 27.21, static_kp: 63.86, d: 0.01949, switch_fraction: 0.1153}
    report_gains: {kp: 25.0, kd: 10.0, static_kp: 5.0, d: 0.15, switch_fraction: 0.5}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        randomize_model_error: 0.1
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 10
      pruning_prefix_steps: 250
      sub_env_steps: 5760000
      sampler: TPE, seed 0
      best_trial: 71
      best_value: 0.0291024
      report_value: 0.118415
      wall_time_s: 51.4
      new_trials: 36
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0290461, rms_report: 0.119397, worst_half_tuned: 0.0317294,
      worst_half_report: 0.13383}
    command: mobile-envs tune --controller hybrid --env mobile_envs/Tricycle-v0 --trials 80 --out runs/tune/Tricycle-hybrid
      --gains-file agents/tuned_gains.yml
  dynamic:
    gains: {kp: 4.236, kd: 2.405}
    report_gains: {kp: 25.0, kd: 10.0}
    objective: mean RMS position error of O_m [m], a wrong-way episode counted as 2 m (baselines/direction.py)
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        previous_action: true
        randomize_plant:
          plant_scale: 0.15
          motor_time_constant: [0.0, 0.1]
          action_delay: [0, 2]
          wheel_slip: [0.0, 0.05]
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 29
      pruning_prefix_steps: 250
      sub_env_steps: 4544000
      sampler: TPE, seed 0
      best_trial: 58
      best_value: 0.116172
      report_value: 0.653941
      action_high: [30.0, 40.0]
      wall_time_s: 225.5
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.114196, rms_report: 0.284309, worst_half_tuned: 0.178579,
      worst_half_report: 0.516806, wrong_way_tuned: 2, wrong_way_report: 6}
    command: mobile-envs tune --controller dynamic --env mobile_envs/Tricycle-v0 --trials 80 --out runs/tune/Tricycle-dynamic
      --gains-file agents/tuned_gains.yml
  lyapunov:
    gains: {kx: 28.41, ky: 174.5, ktheta: 20.54}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        randomize_model_error: 0.1
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 19
      pruning_prefix_steps: 250
      sub_env_steps: 5184000
      sampler: TPE, seed 0
      best_trial: 69
      best_value: 0.0375575
      report_value: 0.0844359
      wall_time_s: 135.2
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0367253, rms_report: 0.0922168, worst_half_tuned: 0.0608412,
      worst_half_report: 0.139056}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/Tricycle-v0 --trials 80 --out runs/tune/Tricycle-lyapunov
      --gains-file agents/tuned_gains.yml
  static:
    gains: {kp: 0.51, d: 0.01019}
    report_gains: {kp: 5.0, d: 0.15}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        randomize_model_error: 0.1
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 23
      pruning_prefix_steps: 250
      sub_env_steps: 4928000
      sampler: TPE, seed 0
      best_trial: 46
      best_value: 0.40101
      report_value: 0.539815
      wall_time_s: 83.3
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.399251, rms_report: 0.540477, worst_half_tuned: 0.453116,
      worst_half_report: 0.547918}
    command: mobile-envs tune --controller static --env mobile_envs/Tricycle-v0 --trials 80 --out runs/tune/Tricycle-static
      --gains-file agents/tuned_gains.yml
omni:
  static:
    gains: {kp: 21.1, d: 0.01012}
    report_gains: {kp: 10.0, d: 0.15}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        previous_action: true
        randomize_plant:
          plant_scale: 0.15
          motor_time_constant: [0.0, 0.1]
          action_delay: [0, 2]
          wheel_slip: [0.0, 0.05]
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 23
      pruning_prefix_steps: 250
      sub_env_steps: 4928000
      sampler: TPE, seed 0
      best_trial: 57
      best_value: 0.0225797
      report_value: 0.154508
      wall_time_s: 0.0
      new_trials: 0
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0246036, rms_report: 0.154947, worst_half_tuned: 0.0311937,
      worst_half_report: 0.161476}
    command: mobile-envs tune --controller static --env mobile_envs/Omni-v0 --trials 80 --out runs/tune/Omni-static
      --gains-file agents/tuned_gains.yml
  lyapunov:
    gains: {kx: 26.42, ky: 41.17, ktheta: 11.12}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        previous_action: true
        randomize_plant:
          plant_scale: 0.15
          motor_time_constant: [0.0, 0.1]
          action_delay: [0, 2]
          wheel_slip: [0.0, 0.05]
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 28
      pruning_prefix_steps: 250
      sub_env_steps: 4608000
      sampler: TPE, seed 0
      best_trial: 79
      best_value: 0.0273796
      report_value: 0.199507
      wall_time_s: 59.0
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0697087, rms_report: 0.267185, worst_half_tuned: 0.1231,
      worst_half_report: 0.477763}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/Omni-v0 --trials 80 --out runs/tune/Omni-lyapunov
      --gains-file agents/tuned_gains.yml
steer_castor:
  static:
    gains: {kp: 1.544, d: 0.09806}
    report_gains: {kp: 10.0, d: 0.15}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        previous_action: true
        randomize_plant:
          plant_scale: 0.15
          motor_time_constant: [0.0, 0.1]
          action_delay: [0, 2]
          wheel_slip: [0.0, 0.05]
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 38
      pruning_prefix_steps: 250
      sub_env_steps: 3968000
      sampler: TPE, seed 0
      best_trial: 66
      best_value: 0.129903
      report_value: 0.277747
      wall_time_s: 123.3
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.131247, rms_report: 0.186977, worst_half_tuned: 0.167597,
      worst_half_report: 0.223934}
    command: mobile-envs tune --controller static --env mobile_envs/SteerCastor-v0 --trials 80 --out runs/tune/SteerCastor-static
      --gains-file agents/tuned_gains.yml
  lyapunov:
    gains: {kx: 10.46, ky: 23.99, ktheta: 7.342}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        previous_action: true
        randomize_plant:
          plant_scale: 0.15
          motor_time_constant: [0.0, 0.1]
          action_delay: [0, 2]
          wheel_slip: [0.0, 0.05]
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 21
      pruning_prefix_steps: 250
      sub_env_steps: 5056000
      sampler: TPE, seed 0
      best_trial: 72
      best_value: 0.0346943
      report_value: 0.450327
      wall_time_s: 149.4
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0358807, rms_report: 0.58698, worst_half_tuned: 0.049314,
      worst_half_report: 1.04533}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/SteerCastor-v0 --trials 80 --out
      runs/tune/SteerCastor-lyapunov --gains-file agents/tuned_gains.yml
double_steer:
  static:
    gains: {kp: 1.583, d: 0.05951}
    report_gains: {kp: 5.0, d: 0.15}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        previous_action: true
        randomize_plant:
          plant_scale: 0.15
          motor_time_constant: [0.0, 0.1]
          action_delay: [0, 2]
          wheel_slip: [0.0, 0.05]
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 32
      pruning_prefix_steps: 250
      sub_env_steps: 4352000
      sampler: TPE, seed 0
      best_trial: 12
      best_value: 0.27696
      report_value: 0.3516
      wall_time_s: 110.7
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.319115, rms_report: 0.371225, worst_half_tuned: 0.394859,
      worst_half_report: 0.401834}
    command: mobile-envs tune --controller static --env mobile_envs/DoubleSteer-v0 --trials 80 --out runs/tune/DoubleSteer-static
      --gains-file agents/tuned_gains.yml
  lyapunov:
    gains: {kx: 5.196, ky: 12.41, ktheta: 1.479}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
    objective: mean RMS position error of O_m [m]
    training:
      env_kwargs:
        trajectory: random
        episode_seconds: 10.0
        initial_error: [0.3, 1.8]
        previous_action: true
        randomize_plant:
          plant_scale: 0.15
          motor_time_constant: [0.0, 0.1]
          action_delay: [0, 2]
          wheel_slip: [0.0, 0.05]
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 80
      pruned: 22
      pruning_prefix_steps: 250
      sub_env_steps: 4992000
      sampler: TPE, seed 0
      best_trial: 30
      best_value: 0.107049
      report_value: 0.417937
      wall_time_s: 120.7
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.152821, rms_report: 0.608376, worst_half_tuned: 0.256556,
      worst_half_report: 1.02717}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/DoubleSteer-v0 --trials 80 --out
      runs/tune/DoubleSteer-lyapunov --gains-file agents/tuned_gains.yml
