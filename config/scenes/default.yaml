# The simulator's start-up scene (launch/sim.launch ~scene): one object of each type, each on a
# table position, posM left free. Format: docs/SCENES.md.
objects:
  - name: obj1
    type: cube
    at: posA
  - name: obj2
    type: base
    at: posB
  - name: obj3
    type: roof
    at: posC
