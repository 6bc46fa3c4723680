# A lighter, faster airframe than the paper's (smaller frame and battery, the same stick range):
# the paper's structure with
#   H1: every pole 1.3x as fast (natural frequency x1.3; poles -5.33 +- 20.58j, -20.46, -4.87)
#       and the stick -> angle DC gain x2.0 (a light frame's stabiliser tilts it twice as far per
#       unit of stick): num 9688 * 2.0 * 1.3^4. The faster poles alone (DC gain x1.3) would make
#       the paper's gains slightly BETTER (x/y phase margin 35.6 deg vs 33.2 deg: less lag); the
#       higher stick gain is what hurts them.
#   H2: gain unchanged (gravity), pole x1.3 (more drag per kilogram).
#   H4, H5 gains x1.3 (more yaw and climb authority per stick), H5 pole x1.2.
#   Actuator delay 10 ms (small props), quadratic drag 0.12 /m.
# With the paper's Table I gains (ident::analyzeGains): x/y gain margin 6.8 dB, phase margin
# 25 deg (paper vehicle 11.1 dB, 33 deg), dominant closed-loop pair -1.07 +- 4.37j (damping 0.24;
# paper vehicle -1.03 +- 2.43j, 0.39): clearly more oscillatory, still stable; z 6.6 dB / 55 deg.
name: light
h1_num: [55339.7936]
h1_den: [1.0, 35.984, 821.171, 12503.127, 44983.575]
h2_gain: 8.661
h2_pole_per_s: 0.1236
h4_gain: 4.3836
h5_gain: -17.355
h5_pole_per_s: 2.784
actuator_delay_s: 0.010
drag_quadratic_per_m: 0.12
