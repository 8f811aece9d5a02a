# Pepper's figures the sim uses (NAOqi 2.5 documentation values). Joint names and limits live
# in pepper.urdf; this file holds what a URDF cannot say.
base:
  radius: 0.24               # m, collision cylinder of the omnidirectional base (0.48 m wide)
  max_vel_xy: 0.35           # m/s   NAOqi MaxVelXY default
  max_vel_xy_limit: 0.55     # m/s   NAOqi MaxVelXY maximum
  max_vel_theta: 1.0         # rad/s NAOqi MaxVelTheta default
  max_vel_theta_limit: 2.0   # rad/s NAOqi MaxVelTheta maximum
  max_acc_xy: 0.3            # m/s^2 NAOqi MaxAccXY
  max_acc_theta: 0.75        # rad/s^2 NAOqi MaxAccTheta
  emergency_dec_xy: 12.0     # m/s^2   stopMove: stationary within 0.55/12 = 46 ms
  emergency_dec_theta: 45.0  # rad/s^2 stopMove: 2.0/45 = 44 ms
  security_distance: 0.03    # m, external collision protection: no motion toward an obstacle closer than this
move_to:
  tolerance_xy: 0.002        # m   a moveTo is done when this close ...
  tolerance_theta: 0.002     # rad ... and this well aligned
lasers:                      # Pepper's three base lasers
  height: 0.10               # m above the floor
  start_radius: 0.25         # m from the robot centre (rays begin just outside the base)
  range_max: 3.0             # m from the robot centre
  rays: 15                   # per laser
  fov: 1.0471976             # rad (60 deg) per laser
  yaws: [-1.5707963, 0.0, 1.5707963]   # right, front, left sector centres
  rate_hz: 10.0              # sim time
depth_camera:                # the head's 3D sensor as a virtual laser (depthimage_to_laserscan)
  width: 160
  height: 120
  hfov_deg: 58.0
  vfov_deg: 45.0
  near: 0.1
  far: 8.0
  range_min: 0.4
  range_max: 3.5
  scan_height: 5             # rows around the image centre, min per column
walls:
  height: 2.0                # m, map walls become boxes this tall
  tile: 4.0                  # m, wall rectangles are grouped into one compound body per tile
speech:
  words_per_second: 2.6      # ALTextToSpeech at speed 100
  pause_s: 0.3               # fixed lead-in/out per utterance
  pitch_shift_range: [0.5, 4.0]   # NAOqi accepts 1.0..4.0 (0 = off); 0.5..1 allowed for a deeper voice
head:
  default_speed_fraction: 0.2
voice:                       # robot_sim/voice.py: utterances rendered by espeak-ng (when installed)
  executable: espeak-ng
  voice: en-us
  words_per_minute: 160      # ~2.6 words/s, Pepper at speed 100
  amplitude: 100             # espeak-ng -a (0-200)
  neutral_pitch: 50          # espeak-ng -p for NAOqi pitchShift 1.0
  pitch_per_log_shift: 111.0 # p = 50 + 111 ln(pitchShift): measured F0(p) ~ exp(0.009 p), so F0 follows pitchShift
  timeout_s: 10.0            # wall seconds per rendering
  max_clips: 64              # cache bound (oldest dropped first) ...
  max_bytes: 16777216        # ... and its size bound
lockstep:                    # PepperSim.pace(): a controller holds the sim thread at a sim time until it calls again
  lease_s: 1.0               # wall s: a hold not renewed within this lapses (a dead or stuck client never freezes the sim)
