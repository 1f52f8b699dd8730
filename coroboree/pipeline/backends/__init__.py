"""Where jobs run: the pool of a run (loky, threads, Dask, Ray, Slurm) and the one-BLAS-thread guard."""
