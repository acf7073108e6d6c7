"""Independent second forms of the laws, for tests and the book: the paper's matrix
form (:mod:`~polarsmc.oracles.matrix_form`) and the sympy derivations
(:mod:`~polarsmc.oracles.symbolic`)."""
