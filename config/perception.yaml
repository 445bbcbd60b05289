# Perception defaults (bt_executor.perception). Retune the colours for a room with
#   calibrate_colour FRAME.jpg --colour pink [--roi x,y,w,h]
# which rewrites that colour's line below and keeps the rest of this file.
#
# HSV on OpenCV's scale: hue 0..180, saturation and value 0..255, ranges inclusive.
# A hue range whose low end is above its high end wraps through 180/0 ([170, 5]).
# The defaults sit inside the ranges seen for the course's tubes (pink 140-170,
# green 30-85, blue 85-125, S and V at least 50-100); pink stops short of red
# (hue 175..5), so red and orange objects are not taken for pink tubes.
colours:
  pink: {hue: [140, 171], saturation: [80, 255], value: [50, 255]}
  green: {hue: [38, 85], saturation: [95, 255], value: [50, 255]}
  blue: {hue: [90, 128], saturation: [95, 255], value: [50, 255]}

# Mask clean-up. The kernels are in pixels because what they remove (sensor
# speckle, JPEG colour fringes) has a size in pixels at any resolution; the
# smallest tube is a share of the frame because a tube at a given distance covers
# the same share at any resolution.
blobs:
  open_kernel_px: 3          # removes speckles and colour fringes thinner than this
  close_kernel_px: 5         # fills small holes (labels, noise) inside a tube
  min_area_fraction: 0.00064 # 40 px of the 250x250 preview; a tube at 2 m covers ~90 px

tags:
  side_m: 0.20         # black square of the simulator's tag boards; measure real ones
  accepted_ids: [1, 2, 3]
  # OpenCV's ArUco DetectorParameters, tuned against OpenCV's defaults on the
  # generated suites (tests/perception). detect_image and calibrate_colour take
  # this block from here when a user's file has `tags` without `detector`.
  detector:
    # adaptiveThreshWinSizeMin and adaptiveThreshWinSizeMax (odd, at least 3): one
    # window instead of OpenCV's three (3, 13, 23) costs a third less and finds as
    # many tags, also under light changing by 30-45 % across a board; larger
    # single windows lose small tags in uneven light.
    adaptive_threshold_window_px: 7
    # minMarkerDistanceRate: OpenCV's 0.125 lets the inner outline of a tag whose
    # first row of bits is black (id 1) displace the tag itself.
    min_marker_distance_rate: 0.05
    # minMarkerPerimeterRate, a share of the frame's larger side: smaller
    # candidates (6 px sides at 250x250; the smallest tag seen in whole missions
    # has 11 px) cannot be decoded, and skipping them saves a sixth of the time.
    min_marker_perimeter_rate: 0.1
    # A second look at every frame, for the ids the first missed (0 turns it off;
    # it costs about as much as the first): a 17 px window that reads only each
    # cell's centre (perspectiveRemoveIgnoredMarginPerCell, OpenCV 0.13) and lets
    # half the border's bits read white (maxErroneousBitsInBorderRate, OpenCV
    # 0.35) finds tags of 24-41 px behind a 5-9 px motion streak, which the first
    # does not even outline. On such frames (tests/perception's small blurred
    # tags, 100 each, seeds not tuned on) recall rose from 0.67-0.75 to 0.87-0.88
    # at 640x480 and from 0.68-0.70 to 0.81-0.86 at 250x250, no id misread.
    blur_window_px: 17
    blur_cell_margin_rate: 0.3
    blur_border_error_rate: 0.5

camera:
  # Used only where no CameraInfo is at hand (detect_image and calibrate_colour
  # on saved frames); the executor takes K from camera_info. The OAK-D's colour
  # sensor sees about 69 degrees across, but the 250x250 preview is cropped from its
  # centre: about 42 degrees (2 * atan(125 / fx) with a recorded camera_info's fx).
  horizontal_fov_deg: 42.0

lidar:
  window_rad: 0.0873                     # +-5 degrees around the bearing

calibration:
  min_saturation: 60     # the tube's blob: pixels at least this saturated ...
  min_value: 40          # ... and at least this bright
  trim_percent: 2.0      # ignore the extreme 2 % of the blob's pixels per channel
  hue_margin: 4          # widen the observed hue spread by this either side
  saturation_margin: 25  # lower the observed low saturation by this
  value_margin: 30       # lower the observed low value by this (shadows, dimmer light)
