# A lighter, faster airframe (about 1.2 kg, 8-inch props, an aggressive attitude tuning with a
# large tilt per stick): H1 complex pair wn 22 rad/s, damping 0.30 (-6.6 +- 20.99j), real poles
# -20 and -6, DC gain 1.5 rad per stick (2.4 x the paper's: the same stick asks for more tilt);
# H2 pole 0.2 /s (more drag per mass); H4 5.0 rad/s per stick; H5 -20 m/s^2 per stick, pole
# 2.0 /s. Actuator delay 10 ms. The paper's gains on it double the horizontal loop gain: the
# x/y phase margin falls to about a third and the step rings (docs/identification.md).
name: light
h1_num: [87120.0]
h1_den: [1.0, 39.2, 947.2, 14168.0, 58080.0]
h2_gain: 9.2
h2_pole_per_s: 0.2
h4_gain: 5.0
h5_gain: -20.0
h5_pole_per_s: 2.0
actuator_delay_s: 0.01
drag_quadratic_per_m: 0.02
