# Seed 2 of the issue 22 record, over sweeps/paper_session.yaml: sigma/sigma0 0.5-10, cut while the
# study ran so that both seeds finished in the session (its sigma 20 runs at phi 0.78-0.80 cost
# about 1 CPU-hour more); its sigma <= 10 components enter the seed combination, sigma 20 is seed 1's.
#   python sweeps/paper_study.py --root ROOT --seeds 2 --layer sweeps/paper_session.yaml sweeps/paper_session_seed2.yaml
simulate:
  sigma: [0.5, 1, 2, 5, 10]
