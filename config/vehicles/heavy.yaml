# A heavier, slower airframe (about 4 kg on the paper's frame size, less thrust to spare):
# less tilt per stick and less climb and yaw authority, so the paper's gains make it sluggish.
# H1: complex pair wn 15.0 rad/s, damping 0.32 (-4.8 +- 14.21j), real poles -14.0 and -5.2,
# DC gain 0.42 rad per stick (paper 0.615); H2 gain 8.3, pole 0.07 /s (less drag per mass);
# H4 2.4 rad/s per stick (paper 3.372); H5 -9.5 m/s^2 per stick, pole 1.7 /s (paper -13.35,
# 2.32). Actuator delay 20 ms (larger motors spin up slower), quadratic drag 0.02 /m.
name: heavy
h1_num: [6879.6]
h1_den: [1.0, 28.8, 482.12, 5018.88, 16380.0]
h2_gain: 8.3
h2_pole_per_s: 0.07
h4_gain: 2.4
h5_gain: -9.5
h5_pole_per_s: 1.7
actuator_delay_s: 0.02
drag_quadratic_per_m: 0.02
