"""Automatic configuration of the EMO solvers with SMAC3 (MAC-style: several indicators as objectives).

``space`` builds the configuration spaces, ``runner.target`` is the one target-algorithm run,
``tuner.tune`` drives SMAC3 (resumable, Dask-parallel), ``seeds`` keeps tuning and evaluation seeds
apart, ``cli`` adds ``flyover tune``. SMAC3 is imported only inside the functions that need it.
"""
