"""The model: the robot's kinematics (10)/(11) and dynamics (8)/(19), the reference
model (12), one closed-loop run's set-up (:class:`~polarsmc.model.case.Case`) and the
paper's six scenarios (Table II).  Imports only :mod:`polarsmc.base`."""
