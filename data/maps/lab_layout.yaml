# Source of data/maps/lab.{pgm,yaml}: regenerate with `python -m robot_sim.make_lab_map`.
# A 20 x 14 m lab: an entrance hall, a main corridor (y 5..7), a side corridor (x 9..11) and the
# four departments as rooms with 1.5 m doorways. Coordinates in metres, map frame.
# The main corridor has pilasters (0.3 m wide, 0.15 m deep) on alternating sides every ~1.2-2.3 m,
# as real corridors have door frames and pillars: straight parallel walls alone give identical
# scans all along, and nothing would pin the localizer's position along the corridor.
name: lab
resolution: 0.05
building: [0.0, 0.0, 20.0, 14.0]   # xmin, ymin, xmax, ymax: free inside, walls drawn on it
margin: 0.5                        # unknown space around the building (as map_saver leaves it)
wall_thickness: 0.15
walls:                             # axis-aligned segments [x0, y0, x1, y1], centred on the line
  - [0, 0, 20, 0]                  # outer walls
  - [20, 0, 20, 14]
  - [20, 14, 0, 14]
  - [0, 14, 0, 0]
  - [0, 5, 20, 5]                  # south side of the main corridor
  - [0, 7, 9, 7]                   # north side, west of the side corridor
  - [11, 7, 20, 7]                 # north side, east of the side corridor
  - [6, 0, 6, 5]                   # entrance hall | retail
  - [13, 0, 13, 5]                 # retail | healthcare
  - [9, 7, 9, 14]                  # education | side corridor
  - [11, 7, 11, 14]                # side corridor | tourism
doors:                             # rectangles cleared after the walls are drawn
  - {name: entrance hall, rect: [1.0, 4.8, 5.0, 5.2]}
  - {name: retail, rect: [8.75, 4.8, 10.25, 5.2]}
  - {name: healthcare, rect: [15.75, 4.8, 17.25, 5.2]}
  - {name: education, rect: [3.5, 6.8, 5.0, 7.2]}
  - {name: tourism, rect: [10.8, 10.5, 11.2, 12.0]}   # off the side corridor only
furniture:                         # occupied rectangles inside rooms
  - {name: retail shelves, rect: [6.6, 1.0, 7.2, 3.8]}
  - {name: hospital bed, rect: [18.2, 0.8, 19.4, 2.8]}
  - {name: classroom desks, rect: [1.0, 11.5, 3.0, 12.5]}
  - {name: tourism map table, rect: [17.5, 11.0, 19.0, 12.5]}
  - {name: reception desk, rect: [0.6, 0.6, 1.6, 1.4]}
fixtures:                          # occupied rectangles on the corridor walls (grid faces: y 5.1, 6.9)
  - {name: pilaster N1, rect: [5.2, 6.75, 5.5, 6.9]}     # east frame of the education door
  - {name: pilaster S1, rect: [7.5, 5.1, 7.8, 5.25]}     # ~1 m west of the retail door
  - {name: pilaster S2, rect: [11.9, 5.1, 12.2, 5.25]}
  - {name: pilaster N2, rect: [13.4, 6.75, 13.7, 6.9]}
  - {name: pilaster S3, rect: [14.4, 5.1, 14.7, 5.25]}   # ~1 m west of the healthcare door
