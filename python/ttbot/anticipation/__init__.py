"""The anticipation paper's learning (Wang et al., IROS 2011; ALGORITHMS.md part A): the target
predictor, a sparse Gaussian process per axis of the hitting point read from the opponent's
stroke (kernel.py, exact_gp.py, sparse_gp.py, target_model.py; ``ttbot gp``)."""
