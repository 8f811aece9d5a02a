# The lab's departments (map frame of data/maps/lab.yaml, metres / radians). The robot starts
# at `start`, in the entrance hall facing the main corridor.
start: {x: 2.5, y: 2.5, theta: 1.5708}
locations:
  - id: retail
    name: Retail department
    x: 10.0
    y: 2.5
    theta: 3.1416
    description: These shop shelves are where we test our smart-retail projects.
  - id: education
    name: Education department
    x: 4.5
    y: 10.5
    theta: 2.6
    description: In this classroom, robots help children learn.
  - id: tourism
    name: Tourism department
    x: 15.5
    y: 10.5
    theta: 0.3
    description: The interactive city map here helps visitors plan their trip.
  - id: healthcare
    name: Healthcare department
    x: 16.5
    y: 2.0
    theta: 0.0
    description: This hospital bed is used in our assistive-care studies.
