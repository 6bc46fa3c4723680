# The laser's height mirror (sim.launch / onboard.launch laser_height:=mirror): a small mirror
# behind the scanner deflects the first beams of the 270 deg scan (the rear right, which the
# airframe blocks anyway) down to the floor. The simulator's truth and the onboard extraction
# (MirrorHeightNodelet) read the same values; measure them on your vehicle.
mirror_first_beam: 0          # index of the first deflected beam (0 = angle_min, -135 deg)
mirror_beams: 12              # deflected beams (3 deg of the scan)
mirror_deflection_deg: 90.0   # the deflected beams' angle below the scan plane [deg], 30..150 (90: straight down)
mirror_distance_m: 0.05       # laser centre to the mirror along the beam [m], 0..0.5 (it is in the ranges)
