# system: targets of this area (ROS-free library, nodelet, tests); paths relative to the package root.
