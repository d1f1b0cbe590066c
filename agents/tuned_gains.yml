# Tuned gains of the analytic laws, one entry per robot and law, written by
# `mobile-envs tune ... --gains-file agents/tuned_gains.yml` (baselines/tune.py); read by
# agents.make_controller(name, env, gains="tuned"). `held_out` compares the tuned and the report's
# gains on episodes the study never saw; `command` is the run that made the entry; `training.action_high`
# the actuator limits it ran under (entries without it predate that field).
diff_drive:
  hybrid:
    gains: {kp: 45.81, kd: 11.22, static_kp: 5.284, d: 0.07741, switch_fraction: 0.6786}
    report_gains: {kp: 20.0, kd: 10.0, static_kp: 10.0, d: 0.15, switch_fraction: 0.5}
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
      pruned: 14
      pruning_prefix_steps: 250
      sub_env_steps: 5504000
      sampler: TPE, seed 0
      best_trial: 25
      best_value: 0.0352839
      report_value: 0.0459417
      action_high: [60.0, 60.0]
      wall_time_s: 414.6
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0368986, rms_report: 0.0473262, worst_half_tuned: 0.049781,
      worst_half_report: 0.0575959, wrong_way_tuned: 0, wrong_way_report: 0}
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
    gains: {kx: 16.59, ky: 60.51, ktheta: 15.35}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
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
      pruned: 21
      pruning_prefix_steps: 250
      sub_env_steps: 5056000
      sampler: TPE, seed 0
      best_trial: 75
      best_value: 0.0318621
      report_value: 0.0816519
      action_high: [60.0, 60.0]
      wall_time_s: 302.3
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0360826, rms_report: 0.0974027, worst_half_tuned: 0.051952,
      worst_half_report: 0.137352, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/DiffDrive-v0 --trials 80 --out runs/tune/DiffDrive-lyapunov
      --gains-file agents/tuned_gains.yml
  static:
    gains: {kp: 3.601, d: 0.04711}
    report_gains: {kp: 10.0, d: 0.15}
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
      pruned: 33
      pruning_prefix_steps: 250
      sub_env_steps: 4288000
      sampler: TPE, seed 0
      best_trial: 42
      best_value: 0.0723501
      report_value: 0.155517
      action_high: [60.0, 60.0]
      wall_time_s: 389.4
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0893564, rms_report: 0.15677, worst_half_tuned: 0.124762,
      worst_half_report: 0.164125, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller static --env mobile_envs/DiffDrive-v0 --trials 80 --out runs/tune/DiffDrive-static
      --gains-file agents/tuned_gains.yml
  pure_pursuit:
    gains: {lookahead_time: 0.1339, speed_gain: 8.474}
    report_gains: {lookahead_time: 0.3, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 40
      pruned: 13
      pruning_prefix_steps: 250
      sub_env_steps: 2368000
      sampler: TPE, seed 0
      best_trial: 22
      best_value: 0.0477665
      report_value: 0.0734663
      action_high: [60.0, 60.0]
      wall_time_s: 294.3
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0560156, rms_report: 0.0739232, worst_half_tuned: 0.0883792,
      worst_half_report: 0.106923, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller pure_pursuit --env mobile_envs/DiffDrive-v0 --trials 40 --out
      /work/runs/tune-DiffDrive-pure_pursuit --gains-file agents/tuned_gains.yml
  stanley:
    gains: {cross_track_gain: 12.58, softening_speed: 1.785, speed_gain: 19.73}
    report_gains: {cross_track_gain: 2.5, softening_speed: 0.5, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 40
      pruned: 9
      pruning_prefix_steps: 250
      sub_env_steps: 2624000
      sampler: TPE, seed 0
      best_trial: 29
      best_value: 0.042413
      report_value: 0.0707003
      action_high: [60.0, 60.0]
      wall_time_s: 422.5
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0507341, rms_report: 0.0659644, worst_half_tuned: 0.0762821,
      worst_half_report: 0.0876532, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller stanley --env mobile_envs/DiffDrive-v0 --trials 40 --out /work/runs/tune-DiffDrive-stanley
      --gains-file agents/tuned_gains.yml
  mpc:
    gains: {position_weight: 14.81, heading_weight: 1.83, speed_weight: 0.132, turn_weight: 0.0001578}
    report_gains: {position_weight: 100.0, heading_weight: 1.0, speed_weight: 0.01, turn_weight: 0.0001}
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
        reference_preview: true
      episodes: 16
      first_seed: 0
      steps_per_episode: 1000
      trials: 20
      pruned: 2
      pruning_prefix_steps: 250
      sub_env_steps: 368000
      sampler: TPE, seed 0
      best_trial: 19
      best_value: 0.0414418
      report_value: 0.0850461
      action_high: [60.0, 60.0]
      wall_time_s: 802.1
      new_trials: 20
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0434194, rms_report: 0.160242, worst_half_tuned: 0.0635495,
      worst_half_report: 0.284488, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller mpc --env mobile_envs/DiffDrive-v0 --trials 20 --out /work/runs/tune-DiffDrive-mpc
      --episodes 16 --gains-file agents/tuned_gains.yml
tricycle:
  hybrid:
    gains: {kp: 7.009, kd: 2.493, static_kp: 0.5368, d: 0.0365, switch_fraction: 0.174}
    report_gains: {kp: 25.0, kd: 10.0, static_kp: 5.0, d: 0.15, switch_fraction: 0.5}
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
      pruned: 6
      pruning_prefix_steps: 250
      sub_env_steps: 6016000
      sampler: TPE, seed 0
      best_trial: 75
      best_value: 0.0901919
      report_value: 0.357212
      action_high: [30.0, 40.0]
      wall_time_s: 610.5
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.132453, rms_report: 0.48062, worst_half_tuned: 0.215534,
      worst_half_report: 0.732278, wrong_way_tuned: 0, wrong_way_report: 0}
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
    gains: {kx: 16.05, ky: 18.77, ktheta: 2.553}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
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
      pruned: 22
      pruning_prefix_steps: 250
      sub_env_steps: 4992000
      sampler: TPE, seed 0
      best_trial: 65
      best_value: 0.068592
      report_value: 0.197877
      action_high: [30.0, 40.0]
      wall_time_s: 190.6
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.110309, rms_report: 0.219036, worst_half_tuned: 0.183441,
      worst_half_report: 0.363939, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/Tricycle-v0 --trials 80 --out runs/tune/Tricycle-lyapunov
      --gains-file agents/tuned_gains.yml
  static:
    gains: {kp: 1.533, d: 0.05814}
    report_gains: {kp: 5.0, d: 0.15}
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
      pruned: 31
      pruning_prefix_steps: 250
      sub_env_steps: 4416000
      sampler: TPE, seed 0
      best_trial: 60
      best_value: 0.466853
      report_value: 0.545457
      action_high: [30.0, 40.0]
      wall_time_s: 412.0
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.498958, rms_report: 0.561439, worst_half_tuned: 0.565489,
      worst_half_report: 0.58844, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller static --env mobile_envs/Tricycle-v0 --trials 80 --out runs/tune/Tricycle-static
      --gains-file agents/tuned_gains.yml
  pure_pursuit:
    gains: {lookahead_time: 0.2561, speed_gain: 22.73}
    report_gains: {lookahead_time: 0.3, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 40
      pruned: 14
      pruning_prefix_steps: 250
      sub_env_steps: 2304000
      sampler: TPE, seed 0
      best_trial: 21
      best_value: 0.0732761
      report_value: 0.11199
      action_high: [30.0, 40.0]
      wall_time_s: 202.9
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.102627, rms_report: 0.144669, worst_half_tuned: 0.174234,
      worst_half_report: 0.242551, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller pure_pursuit --env mobile_envs/Tricycle-v0 --trials 40 --out
      /work/runs/tune-Tricycle-pure_pursuit --gains-file agents/tuned_gains.yml
  stanley:
    gains: {cross_track_gain: 1.762, softening_speed: 0.05565, speed_gain: 12.73}
    report_gains: {cross_track_gain: 2.5, softening_speed: 0.5, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 40
      pruned: 10
      pruning_prefix_steps: 250
      sub_env_steps: 2560000
      sampler: TPE, seed 0
      best_trial: 30
      best_value: 0.0983953
      report_value: 0.138056
      action_high: [30.0, 40.0]
      wall_time_s: 137.9
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.118913, rms_report: 0.150838, worst_half_tuned: 0.193785,
      worst_half_report: 0.239324, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller stanley --env mobile_envs/Tricycle-v0 --trials 40 --out /work/runs/tune-Tricycle-stanley
      --gains-file agents/tuned_gains.yml
  mpc:
    gains: {position_weight: 1.37, heading_weight: 0.01869, speed_weight: 0.3555, turn_weight: 0.002183}
    report_gains: {position_weight: 100.0, heading_weight: 1.0, speed_weight: 0.01, turn_weight: 0.0001}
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
        reference_preview: true
      episodes: 16
      first_seed: 0
      steps_per_episode: 1000
      trials: 20
      pruned: 0
      pruning_prefix_steps: 250
      sub_env_steps: 400000
      sampler: TPE, seed 0
      best_trial: 18
      best_value: 0.0670153
      report_value: 0.371235
      action_high: [30.0, 40.0]
      wall_time_s: 860.0
      new_trials: 20
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.106811, rms_report: 0.412272, worst_half_tuned: 0.167865,
      worst_half_report: 0.780906, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller mpc --env mobile_envs/Tricycle-v0 --trials 20 --out /work/runs/tune-Tricycle-mpc
      --episodes 16 --gains-file agents/tuned_gains.yml
omni:
  static:
    gains: {kp: 23.74, d: 0.01004}
    report_gains: {kp: 10.0, d: 0.15}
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
      pruned: 22
      pruning_prefix_steps: 250
      sub_env_steps: 4992000
      sampler: TPE, seed 0
      best_trial: 43
      best_value: 0.0253853
      report_value: 0.154395
      action_high: [60.0, 60.0, 60.0]
      wall_time_s: 92.6
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0275733, rms_report: 0.154975, worst_half_tuned: 0.0351565,
      worst_half_report: 0.161535, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller static --env mobile_envs/Omni-v0 --trials 80 --out runs/tune/Omni-static
      --gains-file agents/tuned_gains.yml
  lyapunov:
    gains: {kx: 24.42, ky: 34.26, ktheta: 9.98}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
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
      pruned: 17
      pruning_prefix_steps: 250
      sub_env_steps: 5312000
      sampler: TPE, seed 0
      best_trial: 56
      best_value: 0.0282836
      report_value: 0.0942682
      action_high: [60.0, 60.0, 60.0]
      wall_time_s: 81.1
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0315883, rms_report: 0.116684, worst_half_tuned: 0.0452754,
      worst_half_report: 0.174111, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/Omni-v0 --trials 80 --out runs/tune/Omni-lyapunov
      --gains-file agents/tuned_gains.yml
  dynamic:
    gains: {kp: 68.23, kd: 11.86}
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
      trials: 40
      pruned: 12
      pruning_prefix_steps: 250
      sub_env_steps: 2432000
      sampler: TPE, seed 0
      best_trial: 38
      best_value: 0.0408934
      report_value: 0.05024
      action_high: [60.0, 60.0, 60.0]
      wall_time_s: 64.0
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0412422, rms_report: 0.0488317, worst_half_tuned: 0.0568339,
      worst_half_report: 0.0656282, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller dynamic --env mobile_envs/Omni-v0 --trials 40 --out /work/runs/tune-Omni-dynamic
      --gains-file agents/tuned_gains.yml
  hybrid:
    gains: {kp: 114.5, kd: 24.39, static_kp: 9.575, d: 0.01074, switch_fraction: 0.9279}
    report_gains: {kp: 20.0, kd: 10.0, static_kp: 10.0, d: 0.15, switch_fraction: 0.5}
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
      trials: 40
      pruned: 6
      pruning_prefix_steps: 250
      sub_env_steps: 2816000
      sampler: TPE, seed 0
      best_trial: 16
      best_value: 0.0235018
      report_value: 0.0401223
      action_high: [60.0, 60.0, 60.0]
      wall_time_s: 89.9
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0261072, rms_report: 0.041567, worst_half_tuned: 0.0355476,
      worst_half_report: 0.0485447, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller hybrid --env mobile_envs/Omni-v0 --trials 40 --out /work/runs/tune-Omni-hybrid
      --gains-file agents/tuned_gains.yml
  pure_pursuit:
    gains: {lookahead_time: 0.1958, speed_gain: 36.26}
    report_gains: {lookahead_time: 0.3, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 40
      pruned: 13
      pruning_prefix_steps: 250
      sub_env_steps: 2368000
      sampler: TPE, seed 0
      best_trial: 38
      best_value: 0.0349044
      report_value: 0.0734289
      action_high: [60.0, 60.0, 60.0]
      wall_time_s: 353.1
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0366488, rms_report: 0.0739102, worst_half_tuned: 0.0534405,
      worst_half_report: 0.106897, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller pure_pursuit --env mobile_envs/Omni-v0 --trials 40 --out /work/runs/tune-Omni-pure_pursuit
      --gains-file agents/tuned_gains.yml
  mpc:
    gains: {position_weight: 57.44, heading_weight: 0.2142, speed_weight: 0.05941, turn_weight: 0.007135}
    report_gains: {position_weight: 100.0, heading_weight: 1.0, speed_weight: 0.01, turn_weight: 0.0001}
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
        reference_preview: true
      episodes: 16
      first_seed: 0
      steps_per_episode: 1000
      trials: 20
      pruned: 0
      pruning_prefix_steps: 250
      sub_env_steps: 400000
      sampler: TPE, seed 0
      best_trial: 11
      best_value: 0.0213084
      report_value: 0.023691
      action_high: [60.0, 60.0, 60.0]
      wall_time_s: 660.9
      new_trials: 20
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0235747, rms_report: 0.0268529, worst_half_tuned: 0.031265,
      worst_half_report: 0.0367562, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller mpc --env mobile_envs/Omni-v0 --trials 20 --out /work/runs/tune-Omni-mpc
      --episodes 16 --gains-file agents/tuned_gains.yml
  stanley:
    gains: {cross_track_gain: 13.7, softening_speed: 2.168, speed_gain: 24.17}
    report_gains: {cross_track_gain: 2.5, softening_speed: 0.5, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 40
      pruned: 10
      pruning_prefix_steps: 250
      sub_env_steps: 2560000
      sampler: TPE, seed 0
      best_trial: 33
      best_value: 0.0408017
      report_value: 0.0702359
      action_high: [60.0, 60.0, 60.0]
      wall_time_s: 322.2
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.069103, rms_report: 0.0656578, worst_half_tuned: 0.11283,
      worst_half_report: 0.0872084, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller stanley --env mobile_envs/Omni-v0 --trials 40 --out /work/runs/tune-Omni-stanley
      --gains-file agents/tuned_gains.yml
steer_castor:
  static:
    gains: {kp: 0.7899, d: 0.1297}
    report_gains: {kp: 10.0, d: 0.15}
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
      best_trial: 55
      best_value: 0.185616
      report_value: 0.446991
      action_high: [120.0, 120.0, 120.0, 40.0]
      wall_time_s: 256.6
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.186472, rms_report: 0.346042, worst_half_tuned: 0.24787,
      worst_half_report: 0.540071, wrong_way_tuned: 0, wrong_way_report: 2}
    command: mobile-envs tune --controller static --env mobile_envs/SteerCastor-v0 --trials 80 --out runs/tune/SteerCastor-static
      --gains-file agents/tuned_gains.yml
  lyapunov:
    gains: {kx: 5.174, ky: 8.244, ktheta: 4.191}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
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
      pruned: 22
      pruning_prefix_steps: 250
      sub_env_steps: 4992000
      sampler: TPE, seed 0
      best_trial: 79
      best_value: 0.0541341
      report_value: 0.958573
      action_high: [120.0, 120.0, 120.0, 40.0]
      wall_time_s: 287.5
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0507226, rms_report: 0.782964, worst_half_tuned: 0.0671452,
      worst_half_report: 1.14483, wrong_way_tuned: 0, wrong_way_report: 16}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/SteerCastor-v0 --trials 80 --out
      runs/tune/SteerCastor-lyapunov --gains-file agents/tuned_gains.yml
  dynamic:
    gains: {kp: 2.239, kd: 2.477}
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
      trials: 12
      pruned: 0
      pruning_prefix_steps: 250
      sub_env_steps: 960000
      sampler: TPE, seed 0
      best_trial: 12
      best_value: 0.136681
      report_value: 0.275594
      action_high: [120.0, 120.0, 120.0, 40.0]
      wall_time_s: 899.8
      new_trials: 8
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.10309, rms_report: 0.0901365, worst_half_tuned: 0.146891,
      worst_half_report: 0.141811, wrong_way_tuned: 0, wrong_way_report: 6}
    command: mobile-envs tune --controller dynamic --env mobile_envs/SteerCastor-v0 --trials 12 --out
      /work/runs/tune-SteerCastor-dynamic --gains-file agents/tuned_gains.yml
  hybrid:
    gains: {kp: 27.11, kd: 14.84, static_kp: 2.335, d: 0.07377, switch_fraction: 0.9037}
    report_gains: {kp: 20.0, kd: 10.0, static_kp: 10.0, d: 0.15, switch_fraction: 0.5}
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
      episodes: 32
      first_seed: 0
      steps_per_episode: 1000
      trials: 12
      pruned: 1
      pruning_prefix_steps: 250
      sub_env_steps: 448000
      sampler: TPE, seed 0
      best_trial: 3
      best_value: 0.0743515
      report_value: 0.1167
      action_high: [120.0, 120.0, 120.0, 40.0]
      wall_time_s: 425.8
      new_trials: 12
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0752639, rms_report: 0.0574145, worst_half_tuned: 0.114206,
      worst_half_report: 0.0750968, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller hybrid --env mobile_envs/SteerCastor-v0 --trials 12 --out /work/runs/tune-SteerCastor-hybrid
      --episodes 32 --gains-file agents/tuned_gains.yml
  pure_pursuit:
    gains: {lookahead_time: 0.3, speed_gain: 2.0}
    report_gains: {lookahead_time: 0.3, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 32
      first_seed: 0
      steps_per_episode: 1000
      trials: 12
      pruned: 1
      pruning_prefix_steps: 250
      sub_env_steps: 448000
      sampler: TPE, seed 0
      best_trial: 0
      best_value: 0.0749581
      report_value: 0.0749581
      action_high: [120.0, 120.0, 120.0, 40.0]
      wall_time_s: 164.5
      new_trials: 12
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0781628, rms_report: 0.0781628, worst_half_tuned: 0.112285,
      worst_half_report: 0.112285, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller pure_pursuit --env mobile_envs/SteerCastor-v0 --trials 12 --out
      /work/runs/tune-SteerCastor-pure_pursuit --episodes 32 --gains-file agents/tuned_gains.yml
  stanley:
    gains: {cross_track_gain: 8.955, softening_speed: 1.473, speed_gain: 2.292}
    report_gains: {cross_track_gain: 2.5, softening_speed: 0.5, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 32
      first_seed: 0
      steps_per_episode: 1000
      trials: 12
      pruned: 0
      pruning_prefix_steps: 250
      sub_env_steps: 480000
      sampler: TPE, seed 0
      best_trial: 11
      best_value: 0.0842971
      report_value: 0.0898848
      action_high: [120.0, 120.0, 120.0, 40.0]
      wall_time_s: 120.0
      new_trials: 12
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.105681, rms_report: 0.107139, worst_half_tuned: 0.168516,
      worst_half_report: 0.166818, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller stanley --env mobile_envs/SteerCastor-v0 --trials 12 --out
      /work/runs/tune-SteerCastor-stanley --episodes 32 --gains-file agents/tuned_gains.yml
  mpc:
    gains: {position_weight: 2.019, heading_weight: 13.17, speed_weight: 0.005671, turn_weight: 0.0007832}
    report_gains: {position_weight: 100.0, heading_weight: 1.0, speed_weight: 0.01, turn_weight: 0.0001}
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
        reference_preview: true
      episodes: 8
      first_seed: 0
      steps_per_episode: 1000
      trials: 10
      pruned: 0
      pruning_prefix_steps: 250
      sub_env_steps: 100000
      sampler: TPE, seed 0
      best_trial: 7
      best_value: 0.0520089
      report_value: 0.582086
      action_high: [120.0, 120.0, 120.0, 40.0]
      wall_time_s: 871.3
      new_trials: 10
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.0876622, rms_report: 0.756608, worst_half_tuned: 0.139122,
      worst_half_report: 1.0558, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller mpc --env mobile_envs/SteerCastor-v0 --trials 10 --out /work/runs/tune-SteerCastor-mpc
      --episodes 8 --gains-file agents/tuned_gains.yml
double_steer:
  static:
    gains: {kp: 1.583, d: 0.05951}
    report_gains: {kp: 5.0, d: 0.15}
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
      pruned: 32
      pruning_prefix_steps: 250
      sub_env_steps: 4352000
      sampler: TPE, seed 0
      best_trial: 12
      best_value: 0.27696
      report_value: 0.351607
      action_high: [30.0, 30.0, 40.0, 40.0]
      wall_time_s: 161.7
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.31885, rms_report: 0.370609, worst_half_tuned: 0.394328,
      worst_half_report: 0.400603, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller static --env mobile_envs/DoubleSteer-v0 --trials 80 --out runs/tune/DoubleSteer-static
      --gains-file agents/tuned_gains.yml
  lyapunov:
    gains: {kx: 5.461, ky: 12.78, ktheta: 1.4}
    report_gains: {kx: 5.4, ky: 11.3, ktheta: 44.8}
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
      pruned: 31
      pruning_prefix_steps: 250
      sub_env_steps: 4416000
      sampler: TPE, seed 0
      best_trial: 24
      best_value: 0.128151
      report_value: 0.349107
      action_high: [30.0, 30.0, 40.0, 40.0]
      wall_time_s: 138.2
      new_trials: 80
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.162231, rms_report: 0.451491, worst_half_tuned: 0.27507,
      worst_half_report: 0.80903, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller lyapunov --env mobile_envs/DoubleSteer-v0 --trials 80 --out
      runs/tune/DoubleSteer-lyapunov --gains-file agents/tuned_gains.yml
  dynamic:
    gains: {kp: 5.292, kd: 3.426}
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
      trials: 40
      pruned: 11
      pruning_prefix_steps: 250
      sub_env_steps: 2496000
      sampler: TPE, seed 0
      best_trial: 32
      best_value: 0.126163
      report_value: 0.744852
      action_high: [30.0, 30.0, 40.0, 40.0]
      wall_time_s: 167.5
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.128846, rms_report: 0.46705, worst_half_tuned: 0.21034,
      worst_half_report: 0.852964, wrong_way_tuned: 2, wrong_way_report: 5}
    command: mobile-envs tune --controller dynamic --env mobile_envs/DoubleSteer-v0 --trials 40 --out
      /work/runs/tune-DoubleSteer-dynamic --gains-file agents/tuned_gains.yml
  hybrid:
    gains: {kp: 4.642, kd: 2.233, static_kp: 0.5541, d: 0.09312, switch_fraction: 0.1346}
    report_gains: {kp: 25.0, kd: 10.0, static_kp: 5.0, d: 0.15, switch_fraction: 0.5}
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
      trials: 40
      pruned: 4
      pruning_prefix_steps: 250
      sub_env_steps: 2944000
      sampler: TPE, seed 0
      best_trial: 31
      best_value: 0.134944
      report_value: 0.440792
      action_high: [30.0, 30.0, 40.0, 40.0]
      wall_time_s: 255.4
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.28293, rms_report: 0.54212, worst_half_tuned: 0.497956,
      worst_half_report: 0.913386, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller hybrid --env mobile_envs/DoubleSteer-v0 --trials 40 --out /work/runs/tune-DoubleSteer-hybrid
      --gains-file agents/tuned_gains.yml
  pure_pursuit:
    gains: {lookahead_time: 0.4407, speed_gain: 10.95}
    report_gains: {lookahead_time: 0.3, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 40
      pruned: 15
      pruning_prefix_steps: 250
      sub_env_steps: 2240000
      sampler: TPE, seed 0
      best_trial: 21
      best_value: 0.10335
      report_value: 0.137944
      action_high: [30.0, 30.0, 40.0, 40.0]
      wall_time_s: 123.7
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.131364, rms_report: 0.172629, worst_half_tuned: 0.227995,
      worst_half_report: 0.295982, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller pure_pursuit --env mobile_envs/DoubleSteer-v0 --trials 40 --out
      /work/runs/tune-DoubleSteer-pure_pursuit --gains-file agents/tuned_gains.yml
  stanley:
    gains: {cross_track_gain: 1.109, softening_speed: 0.09511, speed_gain: 19.03}
    report_gains: {cross_track_gain: 2.5, softening_speed: 0.5, speed_gain: 2.0}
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
        reference_preview: true
      episodes: 64
      first_seed: 0
      steps_per_episode: 1000
      trials: 40
      pruned: 6
      pruning_prefix_steps: 250
      sub_env_steps: 2816000
      sampler: TPE, seed 0
      best_trial: 11
      best_value: 0.181592
      report_value: 0.214007
      action_high: [30.0, 30.0, 40.0, 40.0]
      wall_time_s: 168.1
      new_trials: 40
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.239172, rms_report: 0.29623, worst_half_tuned: 0.438366,
      worst_half_report: 0.539888, wrong_way_tuned: 0, wrong_way_report: 0}
    command: mobile-envs tune --controller stanley --env mobile_envs/DoubleSteer-v0 --trials 40 --out
      /work/runs/tune-DoubleSteer-stanley --gains-file agents/tuned_gains.yml
  mpc:
    gains: {position_weight: 1.185, heading_weight: 0.013, speed_weight: 0.003335, turn_weight: 0.004476}
    report_gains: {position_weight: 100.0, heading_weight: 1.0, speed_weight: 0.01, turn_weight: 0.0001}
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
        reference_preview: true
      episodes: 16
      first_seed: 0
      steps_per_episode: 1000
      trials: 20
      pruned: 0
      pruning_prefix_steps: 250
      sub_env_steps: 400000
      sampler: TPE, seed 0
      best_trial: 17
      best_value: 0.046097
      report_value: 0.488542
      action_high: [30.0, 30.0, 40.0, 40.0]
      wall_time_s: 479.4
      new_trials: 20
    held_out: {episodes: 64, first_seed: 1000000, rms_tuned: 0.104897, rms_report: 0.634645, worst_half_tuned: 0.180554,
      worst_half_report: 0.911014, wrong_way_tuned: 0, wrong_way_report: 1}
    command: mobile-envs tune --controller mpc --env mobile_envs/DoubleSteer-v0 --trials 20 --out /work/runs/tune-DoubleSteer-mpc
      --episodes 16 --gains-file agents/tuned_gains.yml
