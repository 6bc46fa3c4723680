# Default simulated airframe: the paper's structure with numbers 10-20 % off its fit, as a
# real airframe differs from the model identified on it (different battery, props, payload).
#   H1: complex poles 15 % less damped real part / 12 % lower frequency (-3.48 +- 13.93j vs
#       -4.10 +- 15.83j), real poles -13.7 (-13 %) and -4.30 (+15 %); DC gain +12 %.
#   H2: gain -10 %, pole +16 % (more linear drag); H4 -10 %; H5 gain +12 %, pole -14 %.
#   Actuator delay 15 ms (ESC + motor spin-up of 5-inch props), quadratic drag 0.08 /m
#   (a 0.5 m frame: 0.5 rho Cd A / m ~ 0.08 /m).
name: airframe_a
h1_num: [8371.5]
h1_den: [1.0, 24.9658, 390.4606, 4120.7788, 12151.5232]
h2_gain: 7.795
h2_pole_per_s: 0.1103
h4_gain: 3.035
h5_gain: -14.95
h5_pole_per_s: 2.0
actuator_delay_s: 0.015
drag_quadratic_per_m: 0.08
