# Missing mesh file (relative paths resolve against this file's folder).
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
  obstacles:
    - {type: mesh, file: meshes/no_such_rock.stl, position: [0.5, 0.5, 0.0]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
