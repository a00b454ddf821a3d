"""The anticipation paper's learning (Wang et al., IROS 2011; ALGORITHMS.md part A): the target
predictor, a sparse Gaussian process per axis of the hitting point read from the opponent's
stroke (kernel.py, exact_gp.py, sparse_gp.py, target_model.py; ``ttbot gp``); and the reaction
policy, which preparation pose to move to and when: the MDP's samples (episodes.py), the RBF
basis of Q (rbf_basis.py), LSTD-Q and LSPI (lstdq.py, lspi.py: Algorithm 1), Online LSTD-Q
(online_lstdq.py: Algorithm 2), success on outcome tables (policy_eval.py) and the choice of
the basis by cross validation (policy_cv.py)."""
