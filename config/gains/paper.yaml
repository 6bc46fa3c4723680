# The paper's Table I gains on the paper's identified model (DESIGN.md): the controller's
# default (controller_gains:=). design_gains writes files of this shape for another airframe.
name: paper
f1: -0.3059   # horizontal position [stick/m]
f2: -0.4614   # horizontal velocity [stick/(m/s)]
f3: -0.0509   # height, up positive [stick/m]
f4: 0.0749    # climb rate, up positive [stick/(m/s)]
f5: -0.4943   # NED yaw [stick/rad]
# The design model (vehicle-file keys), used by the feed-forward.
h1_num: [9688.0]
h1_den: [1.0, 27.68, 485.9, 5691.0, 15750.0]
h2_gain: 8.661
h2_pole_per_s: 0.09508
h4_gain: 3.372
h5_gain: -13.35
h5_pole_per_s: 2.32
