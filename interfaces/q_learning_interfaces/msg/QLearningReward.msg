std_msgs/Header header
int16 reward
int16 iteration_num
