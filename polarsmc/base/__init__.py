"""The ground every layer stands on: integer codes of the discrete choices
(:mod:`~polarsmc.base.enums`), the rules that check values at the package's boundary
(:mod:`~polarsmc.base.validation`) and where compiled code is cached
(:mod:`~polarsmc.base.numba_cache`).  Nothing here imports from another layer."""
