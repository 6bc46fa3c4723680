# The paper's identified model (section III) exactly: the controller's design model. With it
# and realism:=ideal the simulated vehicle is the ideal twin of the earlier rounds.
name: paper
h1_num: [9688.0]                               # stick -> angle, H1 = num / den
h1_den: [1.0, 27.68, 485.9, 5691.0, 15750.0]
h2_gain: 8.661                                 # angle -> velocity [m/s^2 per rad]
h2_pole_per_s: 0.09508
h4_gain: 3.372                                 # yaw stick -> yaw rate [rad/s]
h5_gain: -13.35                                # collective -> down acceleration [m/s^2]
h5_pole_per_s: 2.32
actuator_delay_s: 0.0
drag_quadratic_per_m: 0.0
