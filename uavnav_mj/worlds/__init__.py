"""The worlds: procedural layouts of cylinders, starts and targets (``layout``) and the motion of the
moving cylinders and the moving target (``motion``, compiled in ``motionloop``). Pure NumPy: the
MuJoCo scene is built from these in :mod:`uavnav_mj.sim`."""
