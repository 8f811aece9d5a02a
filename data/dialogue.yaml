# Parameters of the dialogue client (dialogue/): flow rules, robot link, chat.
# Durations marked _wall_s are wall-clock seconds of the client; the robot's own
# durations (goal elapsed/eta) are simulated seconds reported by the server.
flow:
  move_distance_m: 0.5          # MoveRobot: a short straight relative move
  turn_angle_deg: 90            # TurnRobot: a quarter turn
  context_size: 20              # turns kept in the context queue
  # MoveRobot direction -> (x, y) unit vector in the robot frame (x forward, y left)
  move_directions:
    forward: [1, 0]
    backward: [-1, 0]
    left: [0, 1]
    right: [0, -1]
  turn_directions:              # TurnRobot direction -> sign of theta (CCW positive)
    left: 1
    right: -1
  # Tour order: location IDs in the order the guide proposes them. Empty = the order of
  # GET /locations (what the server's locations file says).
  tour_order: []
  places_unknown: "our departments"   # said when the robot has not told us its places yet
  lowercase_place_names: true   # "Retail department" is said as "the retail department"
  # The wording follows the visitor: the class of the current utterance, and for neutral
  # utterances ("yes", "ok") and robot events the trend of the visitor's previous turns.
  neutral_follows_trend: true

robot:
  http_timeout_s: 3.0
  follow_poll_wall_s: 0.1       # how often the goal follower polls the goal
  progress_every_wall_s: 1.5    # how often a progress line (distance/ETA) is emitted
  reconnect_initial_wall_s: 0.5 # backoff of the reconnect check while the server is away
  reconnect_max_wall_s: 8.0
  replay_politeness_on_reconnect: true   # a restarted server gets the session's DoPs again
  reset_state_on_start: true    # a new session (visitor) starts from a neutral robot state
  log_pose_every_wall_s: 0.5    # robot poses in the interaction log while a goal runs

chat:
  end_of_input_wait_wall_s: 120 # at end of piped input, let the current robot action finish
  prompt: "you> "
  robot_prefix: "pepper> "
