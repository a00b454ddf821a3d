"""The striking-point paper (Huang et al., IROS 2015; ALGORITHMS.md part B): the database of
prior striking points and its update (issue 12, in progress)."""
