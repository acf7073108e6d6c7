"""The control laws, compiled: the sliding surfaces (14)/(17)/(32)/(34), the paper's
three sliding-mode controllers and Table I's supervisor (:mod:`~polarsmc.laws.sliding`),
and the comparison controllers (Kanayama et al., Dixon et al., Aicardi et al.).  Imports
only :mod:`polarsmc.base` and :mod:`polarsmc.model`."""
