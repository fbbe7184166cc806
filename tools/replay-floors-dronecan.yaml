# Logs of ../shared/logs and ../shared/logs-generations held, on the stock DroneCAN bus
# (landtools replay --transport dronecan --check: landed >= 99 % on a multicopter log, every PX4
# landed transition matched within 0.5 s, none extra), to a documented floor below that target
# (make test-replay-dronecan reads this). Each floor is the log's measured figure less 0.01
# point, so a regression still fails; the reason is what the stock bus lacks for that log
# (docs/replay.md "DroneCAN: the stock bus", its table); plot: the timeline the run writes
# in the log's results folder (build/replay-results/dronecan/logs/<log>/). landed: min
# landed agreement %; missed / extra: PX4 landed transitions allowed unmatched (default 0).

AscendEngineering_UpgradeEnergy_test:
  landed: 96.71
  missed: 1
  extra: 1
  reason: >-
    landing 1.1 s late: GNSS logged at 1 Hz, so the Fix2 vertical speed (5 Hz, held / linear
    between the logged samples) settles under LNDMC_Z_VEL_MAX a second after the EKF's did
  plot: timeline.png

Auterion_px4-ulog-rs_quadrotor_local:
  landed: 93.19
  missed: 2
  extra: 1
  reason: >-
    no 3D fix in the whole log (fix_type < 3): no velocity on the bus; take-off missed, landing
    1.2 s late (the 8-second rule's thrust and rotation only)
  plot: timeline.png

PX4_pyulog_sample_px4_events:
  landed: 98.73
  reason: >-
    29 % of the log without a 3D fix (SITL start); landing 375 ms late (GNSS at 1 Hz)
  plot: timeline.png

SkyRats_SkyanalysisTools_log_29_2021-7-9-16-25-06:
  landed: 98.74
  reason: >-
    take-off in a manual mode (the profile's height-rate stand-in: minimum-thrust limit 0.158,
    not MPC_MANTHR_MIN + 0.01), landing 330 ms early (1 Hz GNSS velocity)
  plot: timeline.png

YoussefChouj_Model_Reference_adaptive-controller_UAV_linux_uav_sead_smallest:
  landed: 87.97
  missed: 1
  reason: >-
    no GNSS topic in the log: no velocity on the bus; take-off missed
  plot: timeline.png

luk8426_flugdrohne_log_45_2023-6-14-12-07-42:
  landed: 26.62
  extra: 1
  reason: >-
    no GNSS topic (armed on the ground indoors): no step trigger, so landed is false from the
    start (nothing received) until the 8-second rule lands it at 6.8 s
  plot: timeline.png

luk8426_flugdrohne_log_55_2023-6-14-16-34-26:
  landed: 21.35
  missed: 2
  extra: 1
  reason: >-
    no 3D fix (indoors): no velocity; the same
  plot: timeline.png

luk8426_flugdrohne_log_57_2023-6-14-16-37-34:
  landed: 92.31
  missed: 1
  extra: 1
  reason: >-
    take-off in a manual mode, 0.83 s late: the thrust passed PX4's manual limit (0.09) at
    207.48 s and the profile's height-rate limit (0.158) only at 208.3 s
  plot: timeline.png

luk8426_flugdrohne_log_66_2023-6-21-08-44-02:
  landed: 98.92
  missed: 1
  extra: 1
  reason: >-
    last landing 0.7 s late (1 Hz GNSS vertical speed)
  plot: timeline.png

luk8426_flugdrohne_log_87_2023-6-21-11-13-34:
  landed: 98.31
  reason: >-
    landing 185 ms late (1 Hz GNSS)
  plot: timeline.png

mengchaoheng_PX4_ulog_plottools_test3:
  landed: 90.21
  missed: 2
  extra: 1
  reason: >-
    no GNSS topic: no velocity; take-off missed, landing 2.4 s late
  plot: timeline.png

mengchaoheng_control_allocation_14_20_09:
  landed: 87.68
  missed: 2
  extra: 3
  reason: >-
    SITL GNSS at 1 Hz and PWM-derived thrust: a blip after take-off, landing 2.4 s late
  plot: timeline.png

toopazo_toopazo_ulg_log_84_2019-5-30-14-41-30:
  landed: 96.97
  missed: 2
  extra: 2
  reason: >-
    1.8 (fixed 50 Hz cadence in PX4): take-off 1.1 s early, landing 1.2 s late; PWM-derived
    thrust and 5 Hz GNSS
  plot: timeline.png

zlite_PX4_flight_review_Sim_SITL_1:
  landed: 98.49
  missed: 1
  extra: 1
  reason: >-
    SITL: landing 1.3 s early, ground contact 1.5 s early: low thrust from the PWM-derived
    commands and the 10 Hz GNSS vertical speed (no EKF) say "no vertical movement" before PX4's
    EKF velocity does
  plot: timeline.png
