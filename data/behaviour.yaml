# The behaviour model (Bothe et al. 2018, Fig. 3): how the robot's actuators follow the
# visitor's politeness. Every utterance's degree of politeness (DoP) is discretised into
# -1 (impolite), 0 (neutral) or 1 (polite) and added to a running sum; the sum is clamped
# to `sum_range` (it saturates, so a long-polite visitor who turns rude is answered within
# a few turns) and mapped through the piecewise-linear curves below (numpy.interp: between
# the points linear, beyond the ends constant).

# A float dop in [-1, 1] is discretised: dop >= polite -> 1, dop <= impolite -> -1, else 0.
dop_thresholds:
  polite: 0.33
  impolite: -0.33

# The cumulative sum is clamped to this range (the curves' common domain).
sum_range: [-5, 5]

curves:
  # x: cumulative DoP sum; y: the actuator value at that sum.
  # LED colour of the face and shoulder LEDs, rgb in [0, 1]: red-ish when the visitor is
  # impolite, white when neutral, green-ish when polite.
  led_rgb:
    x: [-5, -2, 0, 2, 5]
    r: [1.00, 1.00, 1.00, 0.55, 0.10]
    g: [0.10, 0.55, 1.00, 1.00, 1.00]
    b: [0.10, 0.55, 1.00, 0.55, 0.20]
  # HeadPitch in radians; NAOqi's HeadPitch is positive DOWN. Polite: the head rises towards
  # the visitor (negative); impolite: the head lowers (positive). Pepper's limits: -0.706 .. 0.637.
  head_pitch:
    x: [-5, 0, 5]
    y: [0.30, 0.0, -0.25]
  # ALTextToSpeech pitchShift: 1.0 (no shift) at neutral, rising towards both extremes.
  voice_pitch:
    x: [-5, 0, 5]
    y: [1.25, 1.0, 1.15]
  # Navigation speed (ALMotion MaxVelXY, m/s): slower and calmer for a polite visitor,
  # faster for an impatient one. Must stay within 0.1 .. 0.55 m/s (Pepper's limit).
  max_vel_xy:
    x: [-5, 0, 5]
    y: [0.55, 0.35, 0.15]

# Which LED groups show the colour, and how fast the head and LEDs change.
led_groups: [FaceLeds, ShoulderLeds]
led_fade_s: 0.3
head_speed_fraction: 0.15
