# The walls archive/paper_random's cases ran with: its packing (prepared/N10000_seed1.nc) was built
# before the walls became an option, with the random layer (scenes/walls.py, LEGACY). Give this
# file after config.yaml to build figures from this archive (README, "At paper scale"):
#   snakemake -j2 -d results/archive --config archive=archive/paper_random --configfile archive/paper_random/walls.yaml -- results/figures/fig1.pdf
preparation:
  walls: {kind: random}  # min_distance 0.6 d, diameter 1 d: the defaults
# and no second realisations: this archive holds one packing, and config.yaml's seed-2 runs
# use the lattice walls (a figure 2 built from it would otherwise simulate them)
realisations: {seeds: [], cases: []}
