# A heavier, slower airframe than the paper's (bigger battery and payload on the same frame):
# the paper's structure with
#   H1: every pole 0.8x as fast (natural frequency x0.8: the heavier frame's attitude loop is
#       slower; poles -3.28 +- 12.66j, -12.59, -2.99 vs -4.10 +- 15.83j, -15.74, -3.74) and the
#       stick -> angle DC gain x0.8 (more inertia per unit of stick): num 9688 * 0.8 * 0.8^4.
#   H2: gain unchanged (angle -> acceleration is gravity's), pole x0.8 (less drag per kilogram).
#   H4, H5 gains x0.8 (less yaw and climb authority per stick), H5 pole x0.8.
#   Actuator delay 25 ms (bigger props spin up slower), quadratic drag 0.05 /m.
# Kept moderate on purpose: with H1 x0.7, gains x0.75-0.8 and 25 ms a full-model design of the
# paper's targets was unstable. The paper's Table I gains stay stable on it (ident::analyzeGains):
# x/y gain margin 9.0 dB, phase margin 26 deg (paper vehicle 11.1 dB, 33 deg): slower, with more
# overshoot; z 7.2 dB / 55 deg; yaw 90 deg.
name: heavy
h1_num: [3174.5638]
h1_den: [1.0, 22.144, 310.976, 2913.792, 6451.2]
h2_gain: 8.661
h2_pole_per_s: 0.07606
h4_gain: 2.6976
h5_gain: -10.68
h5_pole_per_s: 1.856
actuator_delay_s: 0.025
drag_quadratic_per_m: 0.05
