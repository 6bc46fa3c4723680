# Identification flight (IdentifyNodelet, docs/identify.md): loaded into the nodelet's private
# namespace by launch/identify.launch; launch args ident_* override parts of it.
# The defaults come from the paper's models in closed loop with the Table I gains (the position
# hold stays on during the excitation): per unit of excitation the hold lets x/y move ~3 m at
# 0.1 Hz and 0.9 m at 0.5 Hz, and tilts ~1 rad near the 0.5 Hz closed-loop resonance; z moves
# ~3 m at 0.2 Hz (6 m at 0.1 Hz: too much for the vertical box); yaw ~2 rad at 0.1 Hz. At 5 Hz
# the angle response is only 0.011 rad per unit (H1 rolls off past its 2.5 Hz pair), so the
# lat/lon amplitude is as large as the tilt limit allows on every vehicle file: config/vehicles/
# light.yaml under Table I resonates at 0.7 Hz (realism real: 0.12 gave 24.5 deg of tilt there and
# tripped the 25 deg limit on the estimate; 0.1 ~20 deg; ~6 deg on paper). On the other vehicles
# ident_amplitude:=0.15 gives more coherence near 5 Hz.
channels: "lat lon col ped"   # flown in this order
start_settle_s: 5.0           # ready (flight state mission) and steady this long first [s], 0..600
settle_s: 5.0                 # before and after each channel, at least [s], 0..60
settle_timeout_s: 30.0        # a settle still moving after this aborts [s], settle_s..600
max_hover_speed_mps: 0.2      # |velocity| counted as steady [m/s], (0, 2]
max_amplitude: 0.3            # cap on any excitation [stick], (0, 1]
box_horizontal_m: 1.5         # excursion box half size, x and y, around the start [m], (0, 50]
box_vertical_m: 0.5           # excursion box half size, z [m], (0, 10]
max_tilt_deg: 25.0            # roll/pitch tilt limit [deg], (0, 80]
max_channel_s: 120.0          # 2 settle_s + sweep + PRBS of one channel must fit [s], (0, 3600]
soft_tilt_fraction: 0.7       # excitation scaled down above this fraction of max_tilt_deg, (0, 1] (1: off)
min_excitation_gain: 0.2      # ... not below this, [0, 1]
excitation_recover_s: 5.0     # ... and back up with this time constant [s], (0, 600]
ready_state: mission          # flight/state that must hold; "" = no flight manager
max_state_age_s: 0.2          # odom older than this behind the stick: no state [s]

# Per channel: the sweep (fitted by `identify`) then the PRBS (its held-out check).
lat:
  sweep: {f0_hz: 0.1, f1_hz: 5.0, amplitude: 0.1, duration_s: 80.0, fade_s: 2.0}  # x within ~0.3 m, tilt < 6 deg (paper)
  prbs: {bit_period_s: 0.05, amplitude: 0.1, duration_s: 25.0, seed: 1}
lon:
  sweep: {f0_hz: 0.1, f1_hz: 5.0, amplitude: 0.1, duration_s: 80.0, fade_s: 2.0}
  prbs: {bit_period_s: 0.05, amplitude: 0.1, duration_s: 25.0, seed: 2}
col:
  # H5's pole is at 0.37 Hz; below 0.25 Hz the weak height loop (F3) lets z wander out of the box
  # (0.08 from 0.2 Hz left the 0.5 m box 5 s into the sweep on paper.yaml, ideal twin).
  sweep: {f0_hz: 0.25, f1_hz: 3.0, amplitude: 0.04, duration_s: 80.0, fade_s: 2.0}
  prbs: {bit_period_s: 0.1, amplitude: 0.04, duration_s: 25.0, seed: 3}
ped:
  sweep: {f0_hz: 0.1, f1_hz: 5.0, amplitude: 0.12, duration_s: 80.0, fade_s: 2.0}  # yaw within ~14 deg
  prbs: {bit_period_s: 0.05, amplitude: 0.12, duration_s: 25.0, seed: 4}
