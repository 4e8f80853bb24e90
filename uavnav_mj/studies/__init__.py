"""Studies on Ray: training sweeps (``python -m uavnav_mj.studies.sweep``) and the tuning of the filter's
gains (``python -m uavnav_mj.studies.tune``). They sit above the benchmark and training. ``rules`` holds
what the decision rules of ``ours-zeroshot``'s design rounds share (``docs/research/``)."""
