"""Executors: where episodes and trials run. The local inline and process-pool executors and the Ray
executor (``ray_backend``), used by the benchmark, the sweeps and the tuning."""
