# A further cut over sweeps/paper_cut.yaml: sigma/sigma0 0.5-10, about 1 CPU-hour a seed less (the
# sigma 20 runs at phi 0.78-0.80). The paper study's seed 2 ran with it: its sigma <= 10 components
# enter the seed combination, sigma 20 is seed 1's.
#   python sweeps/paper_study.py --root ROOT --seeds 2 --layer sweeps/paper_cut.yaml sweeps/paper_cut_sigma10.yaml
simulate:
  sigma: [0.5, 1, 2, 5, 10]
