# Per-frame status of the optical-flow velocity sensor; published for every frame,
# including the ones that gave no velocity (quality = 0).
Header header          # stamp = the image's stamp
uint32 features        # tracked feature count in this frame
uint32 inliers         # homography inliers
float32 quality        # 0..1; 0 = no velocity published for this frame
float32 residual_px    # RMS reprojection residual of the inliers [px]
float32 latency_ms     # image arrival to this status [ms, wall]: the wait for imu/data and the processing
string message         # empty when fine, else why the frame gave no velocity
