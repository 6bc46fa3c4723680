<!-- The off-board machine (a laptop on the vehicle's Wi-Fi): rviz with the shipped config, fed
     only by what fits the link: offboard/camera/image (5 Hz, 160x120, sent only while watched),
     scan, odom, TF, planner markers, the map, and the flight manager's state with its failing
     health checks (flight/marker, text over the vehicle; the full /diagnostics and /flight/state
     arrive too: `rostopic echo /diagnostics`). Nothing here is an input of the onboard stack.
     First set the network environment on both sides (docs/network.md):
       export ROS_MASTER_URI=http://<vehicle address>:11311 ROS_IP=<this laptop's address>
       bash scripts/check_network.sh offboard <vehicle address>
       roslaunch uav_indoor_nav offboard.launch
     headless:=true runs rviz under xvfb-run (tests, screenshots). -->
<launch>
  <arg name="config" default="$(find uav_indoor_nav)/config/uav_indoor_nav.rviz"/>
  <arg name="headless" default="false" doc="run rviz under xvfb-run (no display)"/>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" output="log"
        launch-prefix="$(eval 'xvfb-run -a -s \'-screen 0 1280x1024x24\'' if headless else '')"/>
</launch>
