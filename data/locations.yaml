# The lab's departments (map frame of data/maps/lab.yaml, metres / radians). The robot starts
# at `start`, in the entrance hall facing the main corridor.
start: {x: 2.5, y: 2.5, theta: 1.5708}
locations:
  - id: retail
    name: Retail department
    x: 10.0
    y: 2.5
    theta: 3.1416
    description: The retail department, with the shop shelves of our smart-retail projects.
  - id: education
    name: Education department
    x: 4.5
    y: 10.5
    theta: 2.6
    description: The education department, where robots help children learn in the classroom.
  - id: tourism
    name: Tourism department
    x: 15.5
    y: 10.5
    theta: 0.3
    description: The tourism department, with the interactive city map for visitors.
  - id: healthcare
    name: Healthcare department
    x: 16.5
    y: 2.0
    theta: 0.0
    description: The healthcare department, with the hospital bed of our assistive-care studies.
