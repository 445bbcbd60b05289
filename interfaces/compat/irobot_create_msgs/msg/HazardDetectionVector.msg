# All hazards detected now; an empty vector means none.
std_msgs/Header header
HazardDetection[] detections
