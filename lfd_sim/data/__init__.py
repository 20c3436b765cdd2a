"""The demonstration file: ``demofile`` (the format every teacher writes and every method reads).

The field's formats (robomimic, LeRobot) are :mod:`lfd_sim.exports`, above the environments they replay in.
"""
