# Postural synergies of the anthropomorphic hand (DEXMART): principal
# components of the 32 grasp postures scripts/make_postures.py generates
# (power, cylinder, tripod, pinch and open postures), and a few grasps
# projected onto the first three eigenpostures with the fingertip error
# that costs.
system: kinematics
hand: ../../hands/anthropomorphic.yaml
synergies:
  postures: ../../hands/anthropomorphic-postures.csv
  components: 3
  project:
    - {posture: power-sphere-r40mm-z90mm}
    - {posture: tripod-sphere-r20mm-y90mm-abd+0.0}
    - {posture: pinch-3}
    - name: flat-hand
      joints: [0, 0.2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
