# A four-finger anthropomorphic hand (thumb, index, middle, ring; 16 joints),
# described by hands/anthropomorphic.urdf, which
# scripts/make_anthropomorphic_urdf.py writes. Joint limits and torque limits
# (URDF effort) come from the URDF; each finger is the chain from the palm
# link to its fingertip link, whose origin is the fingertip sphere's centre.
name: anthropomorphic
urdf: anthropomorphic.urdf
palm_link: palm
fingers:
  - {name: thumb, tip_link: thumb_tip, radius: 0.009, max_force: 12, model: soft, mu: 0.9, mu_torsion: 0.004}
  - {name: index, tip_link: index_tip, radius: 0.009, max_force: 8, model: soft, mu: 0.9, mu_torsion: 0.004}
  - {name: middle, tip_link: middle_tip, radius: 0.009, max_force: 8, model: soft, mu: 0.9, mu_torsion: 0.004}
  - {name: ring, tip_link: ring_tip, radius: 0.009, max_force: 8, model: soft, mu: 0.9, mu_torsion: 0.004}
