# Reference for the outer-loop controller, produced by the planner.
# All vectors in the header's frame_id (normally "odom", ENU, REP-103).
Header header
geometry_msgs/Point position        # [m]
geometry_msgs/Vector3 velocity      # [m/s]
geometry_msgs/Vector3 acceleration  # [m/s^2]
float64 yaw                         # [rad], ENU: 0 = +x (east), counter-clockwise positive
float64 yaw_rate                    # [rad/s], counter-clockwise positive
