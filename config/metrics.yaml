# The numbers in the metric definitions (docs/DESIGN.md "metrics.json"), read by scripts/metrics_node.py
# (its ~param defaults) and by common/flight_events.h (the planner's loop harness), so that both
# score a flight the same way.
body_radius: 0.43    # [m] contact: clearance below this (the vehicle's radius with its guards)
loop_leave_m: 5.0    # [m] loop_closed: got farther than this from the start ...
loop_return_m: 1.5   # [m] ... and then came back within this
