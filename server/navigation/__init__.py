"""Map-based navigation, in Nav2's pieces: map (map_io), costmap, planner, controller,
localizer, and the navigator that runs a goal's life cycle."""
