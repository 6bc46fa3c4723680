# Faults the system rides through without a failsafe: half the laser beams dropped, a 50 Pa
# barometer spike (0.2 s, about 4 m of height for the gate to reject), the lights dimmed to 40%.
faults:
  - {at: 11.0, duration: 3.0, what: laser_dropout, fraction: 0.5}
  - {at: 15.0, duration: 0.2, what: baro_spike, magnitude_pa: 50}
  - {at: 17.0, duration: 3.0, what: lights_dim, gain: 0.4}
