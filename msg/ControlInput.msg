# Stick commands to the inner-loop stabiliser (paper: delta_lat, delta_lon, delta_col, delta_ped),
# in the usual RC stick sense, which is the paper's FRD/NED sense:
#   lat > 0 rolls right, lon > 0 pitches nose-down (flies forward),
#   col > 0 climbs, ped > 0 yaws clockwise seen from above (to the right).
# Dimensionless, each saturated to [-1, 1] by the controller; the vehicle/simulator
# rejects (and counts) non-finite or out-of-range values.
Header header
float64 lat   # [-1, 1]
float64 lon   # [-1, 1]
float64 col   # [-1, 1]
float64 ped   # [-1, 1]
