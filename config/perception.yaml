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
    # A second look at a streaked frame, for the ids the first missed (0 turns it,
    # and the smeared look below, off; it costs about as much as the first): a 17 px
    # window that reads only each cell's centre
    # (perspectiveRemoveIgnoredMarginPerCell, OpenCV 0.13) and lets
    # half the border's bits read white (maxErroneousBitsInBorderRate, OpenCV
    # 0.35) finds tags of 24-41 px behind a 5-9 px motion streak, which the first
    # does not even outline. On such frames (tests/perception's small blurred
    # tags, 100 each, seeds not tuned on) recall rose from 0.67-0.75 to 0.87-0.88
    # at 640x480 and from 0.68-0.70 to 0.81-0.86 at 250x250, no id misread.
    blur_window_px: 17
    blur_cell_margin_rate: 0.3
    blur_border_error_rate: 0.5
    # The second look runs only behind a horizontal motion streak of at least
    # blur_min_streak_px (estimated per frame from the width of its vertical edges;
    # 0: on every frame): behind a shorter one the first look's 7 px window reads every
    # tag it can, and skipping the second look pays for the estimate.
    blur_min_streak_px: 2.5
    # The smeared look (issue 13): from a streak of smear_min_streak_px (0: never) the
    # second look reads a copy of the frame sharpened along its rows instead, and then
    # fits a model of a streaked tag (16 cells, border and quiet zone averaged along the
    # streak; perception/smeared_tags.py) to the dark quads no look has read: a streak
    # of two cells leaves no bit a threshold can read, but the fit reads it. On hard
    # tag frames (tests/perception/hard_tag_frames.py; tuned on seeds 1, 3, 5, 7, 11,
    # 13, 17, 19, 23 and 99, 3000 frames) recall rose from 0.839 to 0.984, by streak
    # 3-4 px 0.94 -> 0.99, 4-5 px 0.84 -> 0.98, 5-6 px 0.62 -> 0.98, 6-7 px 0.49 ->
    # 0.95, no id misread.
    # The estimate runs short on long streaks: from 3.5 px the smeared look read 0.2 %
    # fewer of these tags, from 4.0 px fewer still.
    # The smeared look's streak lengths are pixels of a 250 px wide frame, scaled with
    # a wider frame's width (a turn's streak and a tag's cells scale with the focal length).
    smear_min_streak_px: 3.0
    # The sharpening undoes streaks of these lengths, with this noise-to-signal ratio:
    # one fixed range read more than one centred on the estimate (which can be pixels off).
    smear_sharpen_streaks_px: [5.0, 8.0]
    smear_noise_ratio: 0.02
    # The adaptive-threshold window (odd) of ArUco's look at the sharpened copy and of
    # the dark quads to fit: sharpened edges need less bridging than the 17 px window
    # gives (17 px: recall 0.970 on seeds 1 and 7, 15 px: 0.982, 13 px: 0.985, 11 px: 0.983).
    smear_window_px: 13
    # A dark quad to fit is darker than the mean of that window around it by this.
    smear_quad_constant: 3
    # The streaks the fit tries (1.5 px apart), pixels, and at most how many quads a
    # frame fits (5 read no more on seeds 1 and 7, and cost more).
    smear_fit_streaks_px: [3.0, 7.5]
    smear_max_fits: 3
    # A fit reads as a tag when its cells lie within this mean share of the contrast of
    # the code's bits, its RMS residual within this share, and paper and ink at least
    # this far apart. On the tuning frames no fit of a decoy (a tag of another id, a
    # pattern in no dictionary) or of anything else came within 0.125 of an accepted
    # code, while the tags' fits lay within 0.19 (median 0.07); 0.2 read 2 tags in 1800 more.
    smear_max_bit_error: 0.15
    smear_max_fit_error: 0.15
    smear_min_contrast: 20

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
