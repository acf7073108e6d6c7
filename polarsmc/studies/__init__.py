"""The book's studies as tested functions: convergence criteria, batches and their
executors, analyses along recorded runs, region maps, sensitivity maps, the repaired
controller's checks and the ledger of the paper's claims.  Built on :mod:`polarsmc.sim`."""
