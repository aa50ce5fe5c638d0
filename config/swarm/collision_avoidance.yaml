# The hand-written collision-avoidance automaton every robot starts from.
# Sensors: h1 front, then every 60 degrees counter-clockwise (h2 front-left ... h6 front-right);
# 0 = nothing seen, 255 = touching; a reading above 100 costs fitness (an obstacle within ~3 cm).
format: fsa_evolve/moore
version: 1
sensors: 6
states:
  - id: 1                      # q0: cruise
    instruction: MOVE
    param: 200
    transitions:
      - {if: "(h1 > 60 or h2 > 60)", to: 3}   # something ahead or ahead-left: turn right
      - {if: "h6 > 60", to: 2}                # ahead-right: turn left
      - {if: "true", to: 1}
  - id: 2
    instruction: TURN_LEFT
    param: 120
    transitions:
      - {if: "(h1 < 40 and h6 < 40)", to: 1}
      - {if: "true", to: 2}
  - id: 3
    instruction: TURN_RIGHT
    param: 120
    transitions:
      - {if: "(h1 < 40 and h2 < 40)", to: 1}
      - {if: "true", to: 3}
provenance: {author: hand-written, purpose: the paper's starting automaton}
