# Per-scan status of the laser scan-matching odometry; published for every scan, including the
# ones that gave no relative motion.
Header header            # stamp = the scan's stamp
string status            # ok | degenerate | too few points | not converged | bad input
uint32 points            # usable points of the scan
uint32 matched           # inlier associations with the keyframe
float32 overlap          # matched / points
float32 residual_m       # RMS point-to-line residual of the inliers [m]
float32 weakest_sigma_m  # largest translation standard deviation of the match [m]
bool degenerate          # an axis is not constrained (e.g. along a featureless corridor)
bool new_keyframe        # this scan became the keyframe
uint32 keyframes         # keyframes so far
uint32 floor_points      # returns dropped as the floor a tilted scan sees (needs odom's height)
float32 latency_ms       # processing time of this scan [ms]
string message           # empty when fine, else why no relative motion was published
