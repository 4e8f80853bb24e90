"""The safety filters: the CLF-CBF-QP (``cbf``), the sampling shield on the identified vehicle model
(``shield``, ``vehicle``) and the collision forensics (``forensics``). Pure NumPy: nothing here
imports MuJoCo, torch or Stable-Baselines3."""
