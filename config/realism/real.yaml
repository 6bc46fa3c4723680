# The default twin: each part as a sensor/vehicle of this class gives it (docs/realism.md says
# where each number comes from). Every part has its own seeded generator; `enabled: false` on a
# part switches it off and leaves every other noise sequence bit-identical.
profile: real
timing:
  control_delay_s: 0.020        # radio/serial link + flight controller loop
  exposure_s: 0.008             # indoor exposure of a global-shutter USB camera
  camera_latency_s: 0.030       # mid-exposure -> image in the driver (USB transfer, driver)
  ahrs_latency_s: 0.005         # serial AHRS at 100 Hz, one frame + parsing
  camera_clock_offset_s: 0.010  # camera clock vs IMU clock; the onboard side is not told
ahrs:
  tilt_error_rms_deg: 0.4       # MEMS AHRS under vibration (data sheets: 0.3-0.5 deg dynamic)
  tilt_error_tau_s: 30.0        # complementary/Kalman filter with accel-gravity correction
  rotor_frequency_hz: 183.0     # blade-pass of 2-blade props at ~5500 rpm; aliases to 17 Hz
  rotor_frequency_jitter_hz: 3.0
  accel_vibration_mps2: 0.4     # soft-mounted IMU, residual after the sensor's 20-40 Hz DLPF
  gyro_vibration_radps: 0.02
camera:
  distortion: [-0.30, 0.10, 0.0005, -0.0003, 0.0]  # plumb_bob of a ~90 deg diagonal M12 lens
  motion_blur: true
  exposure_gain_rms: 0.08       # auto-exposure hunting under indoor lights
  exposure_gain_tau_s: 4.0
  vignetting_corner_loss: 0.30
  fresh_noise: true
  render_scale: 0.8             # undistorted view at 0.8 fx: 0.55 x the pixels of a full-resolution one
laser:
  ceiling_height_m: 3.0
  grazing_start_deg: 70.0       # UTM-30LX class: returns fade beyond ~70 deg incidence
  grazing_full_deg: 88.0
  dropout_probability: 0.002
  range_sigma_per_m: 0.001      # 1 cm at short range to ~3-4 cm at 30 m (data sheet +-30/50 mm)
  grazing_sigma_gain: 2.0
baro:
  temperature_drift_pa_per_s: 0.02   # warming after power-on: ~1 K over 2 min at 1.5 Pa/K
  ventilation_rms_pa: 1.5            # HVAC pressure wander indoors
  ventilation_tau_s: 8.0
  door_events_per_min: 0.5
  door_step_pa: 6.0
  door_decay_s: 15.0
  rotor_wash_pa_per_mps2: 1.5        # static-port dynamic-pressure error of a small quad
calibration:
  mount_angle_deg: 1.0
  mount_offset_m: 0.01
  focal_error: 0.01
  principal_point_px: 2.0
draft:
  speed_rms_mps: 0.3            # indoor air currents near doors, vents
  tau_s: 20.0
