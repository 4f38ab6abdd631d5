# event_camera_msgs/EventPacket as ros-event-camera/event_camera_msgs defines it for ROS 1: the same fields, types
# and order, so the same MD5 (8a6101b351a64529ac77bd8b71074e52), and their decoders and renderer read ours.
Header header      # stamp: the host time of the packet's first event
uint32 height      # the sensor's
uint32 width
uint64 seq         # counts the packets, to see any lost
uint64 time_base   # unused with evt3 (the times are in the words)
string encoding    # "evt3": Prophesee's EVT 3.0 words, little-endian
bool is_bigendian
uint8[] events
