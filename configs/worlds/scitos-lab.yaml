# Objects of the simulated Scitos floor (configs/maps/scitos-lab.yaml, map frame), for "go to that
# door" and "go there": the four doors off the corridor (y 3 to 5), coloured so that words can
# tell them apart, and the lab's table.
frame: map
objects:
  - {id: door_lab, class: door, position: [2.6, 3.0, 1.0], extent: [0.5, 0.05, 1.0], attributes: {colour: red}}
  - {id: door_kitchen, class: door, position: [9.35, 3.0, 1.0], extent: [0.5, 0.05, 1.0], attributes: {colour: blue}}
  - {id: door_office, class: door, position: [2.1, 5.0, 1.0], extent: [0.6, 0.05, 1.0], attributes: {colour: green}}
  - {id: door_museum, class: door, position: [9.5, 5.0, 1.0], extent: [0.5, 0.05, 1.0], attributes: {colour: yellow}}
  - {id: lab_table, class: table, position: [3.9, 1.2, 0.4], extent: [0.5, 0.4, 0.4]}
