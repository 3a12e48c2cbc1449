"""Force tilings with body forces (paper Sec. III, Fig. 4).

- `tiles`: the tiling of one snapshot (heights of the faces of the periodic weighted Delaunay
  triangulation of the contact network, with the body forces split off) and tiles.nc;
- `cli`: the command `tile`; `plot`: Fig. 4.
"""
