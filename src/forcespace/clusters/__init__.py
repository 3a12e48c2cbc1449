"""Cluster counts N_c(s) in real and force space (paper Sec. IV, Figs. 6, 7).

- `mst`: periodic minimum spanning trees and the counts N_c(s) = N - #(edges <= s) (DBSCAN with
  min_samples = 1), with smoothed derivatives;
- `dataset`: clusters.nc of one run (particle centres and height vertices);
- `cli`: the command `clusters`; `plot`: Figs. 6, 7.
"""
